/* report.h -- conductivity reports of stored tests: CSV and JSON (the
 * machine formats; README "Layout", contracts), raw samples as CSV, and HTML
 * (the document an engineer sends).  Each format is a plug-in of its own
 * file (report_csv.c, report_json.c, report_samples.c, report_html.c)
 * behind one ops table; report_fmt.h says how to add one.
 *
 * JSON: {"report_version":1, "test":{...}, "stages":[...], "events":[...]}
 *   test:   id, uuid, name, status, operator, sample, started_at,
 *           finished_at, backend, scene, seed, software_version, proppant,
 *           fluid, cell_length_m, cell_width_m, fines_mass_fraction, recipe
 *           (the verbatim text), recipe_path, method
 *   stage:  index, closure_stress_MPa, closure_stress_psi, flow_mL_min, dp_kPa,
 *           dp_sd_kPa, viscosity_mPas, viscosity_source, temperature_C,
 *           width_mm, width_l_mm, width_r_mm, conductivity_um2cm,
 *           conductivity_mDft, permeability_D, uncertainty_pct,
 *           k_uncertainty_pct, window_start_s, window_end_s, samples,
 *           time_at_stress_h, stable, status, warnings (array of strings)
 * The JSON schema is schema/report.schema.json (its "version" matches
 * report_version).
 * CSV: one header row with units in the column names, one row per stage.
 * SAMPLES_CSV ("samples-csv"): every frame of the test, one row per tick:
 *   t_s, stage (1-based; empty outside a stage), then every channel in
 *   enum chan order as NAME_UNIT in SI as stored (dp_Pa, flow_m3_per_s,
 *   temp_K ...; see report_samples.c).  Empty field: no reading.
 * HTML: one self-contained page (no network: inline CSS, inline SVG).
 *   Several tests give one page whose conductivity and width plots overlay
 *   them (the paper's Fig. 3); the other formats take exactly one test.
 *
 * Writes to a FILE the caller owns; returns 0 or a negative code with err. */
#ifndef FR_REPORT_H
#define FR_REPORT_H

#include <stdio.h>
#include <stdint.h>
#include "store.h"

#define REPORT_VERSION 1
#define REPORT_MAX_TESTS 8      /* tests overlaid in one HTML report */

/* A format is its position in the registry (report_fmt.h).  The constants
 * name the formats C code writes by itself; any registered format, these
 * and one added later, is found by its name with report_format_parse. */
enum report_format { REPORT_CSV, REPORT_JSON, REPORT_HTML, REPORT_SAMPLES_CSV };

/* "csv", "json", "html", "samples-csv", ...: 0, or FR_EINVAL for a name no
 * format has (*out untouched). */
int report_format_parse(const char *s, enum report_format *out);
/* The format's name, file name extension ("csv") and MIME type with its
 * charset ("text/csv; charset=utf-8"); NULL for no such format. */
const char *report_format_name(enum report_format fmt);
const char *report_format_extension(enum report_format fmt);
const char *report_format_content_type(enum report_format fmt);
/* The registered names for a message, "csv, json, html or samples-csv";
 * returns buf. */
const char *report_format_list(char *buf, size_t len);
int report_write(struct store *st, int64_t test_id, enum report_format fmt,
		 FILE *out, char *err, size_t errlen);
/* ids[0..n), 1 <= n <= REPORT_MAX_TESTS; n > 1 only for a format that
 * overlays tests, REPORT_HTML (FR_EINVAL otherwise, err says so).  Any
 * failure, running out of memory included, is an error with err set: a
 * report is whole or not written. */
int report_write_many(struct store *st, const int64_t *ids, size_t n,
		      enum report_format fmt, FILE *out, char *err, size_t errlen);
/* The same into `path`, atomically: a temporary file in the same directory,
 * fsync'd, renamed over path; on failure path is untouched. */
int report_write_file(struct store *st, const int64_t *ids, size_t n,
		      enum report_format fmt, const char *path, char *err, size_t errlen);
/* The units of the HTML report's plots against closure stress: SI (stress
 * in MPa, kw in um2.cm, width in mm; the default) or field (psi, mD.ft,
 * in), as US labs read conductivity.  The results table shows both systems
 * whichever is chosen, so the SI values stay on the page.  A setting of
 * this process, made once before writing (fracrig report --units); other
 * formats ignore it.  report_units_parse takes "si" or "field". */
enum report_units { REPORT_UNITS_SI = 0, REPORT_UNITS_FIELD };
int  report_units_parse(const char *s, enum report_units *out);
void report_set_units(enum report_units u);

/* The JSON report of test id as a heap string (*out, caller frees). */
int report_json_string(struct store *st, int64_t id, char **out, char *err, size_t errlen);
/* A store_payload_fn (store.h) for store_test_finish_enqueue: the JSON
 * report; ctx is unused. */
int report_payload(void *ctx, struct store *st, int64_t id, char **payload);

#endif
