/* fines.c -- stub: the contract is fines.h; the body follows. */
#include <stdio.h>
#include "fines.h"
#include "err.h"

double fines_drag_factor(double re) { (void)re; return 1.0; }
struct fines *fines_new(const struct fines_params *p, const struct cfd_pack *pk,
			char *err, size_t errlen)
{ (void)p; (void)pk; if (err) snprintf(err, errlen, "fines: not built yet"); return NULL; }
void fines_free(struct fines *f) { (void)f; }
int fines_set_pack(struct fines *f, const struct cfd_pack *pk, char *err, size_t errlen)
{ (void)f; (void)pk; (void)err; (void)errlen; return FR_ESTATE; }
int fines_set_flow(struct fines *f, const double *U, const double *alpha, char *err, size_t errlen)
{ (void)f; (void)U; (void)alpha; (void)err; (void)errlen; return FR_ESTATE; }
long fines_inject(struct fines *f, double mass, char *err, size_t errlen)
{ (void)f; (void)mass; (void)err; (void)errlen; return FR_ESTATE; }
long fines_add(struct fines *f, const double x[3], const double v[3], char *err, size_t errlen)
{ (void)f; (void)x; (void)v; (void)err; (void)errlen; return FR_ESTATE; }
int fines_step(struct fines *f, double dt, char *err, size_t errlen)
{ (void)f; (void)dt; (void)err; (void)errlen; return FR_ESTATE; }
void fines_books(const struct fines *f, struct fines_books *b) { (void)f; (void)b; }
const struct fines_parcel *fines_parcels(const struct fines *f, size_t *n) { (void)f; *n = 0; return NULL; }
const double *fines_deposit(struct fines *f) { (void)f; return NULL; }
int fines_profile(const struct fines *f, int nbins, enum fines_mech mech, double *prof, char *err, size_t errlen)
{ (void)f; (void)nbins; (void)mech; (void)prof; (void)err; (void)errlen; return FR_ESTATE; }
double fines_throat(const struct fines *f, size_t grain, const double n[3]) { (void)f; (void)grain; (void)n; return -1; }
size_t fines_ngrains(const struct fines *f) { (void)f; return 0; }
