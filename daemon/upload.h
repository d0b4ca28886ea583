/* upload.h -- delivering reports to the lab's server (a LIMS) with libcurl.
 *
 * A report is POSTed as application/json with
 *   Idempotency-Key: <test uuid>-v<result version>   (store.h outbox)
 *   Authorization: Bearer <token>                     (if a token_file is set)
 * so a server that keys on the header stores each report once however often
 * it is retried.
 *
 * Verdicts: a 2xx is delivered.  Timeouts, connection and TLS errors, 408,
 * 429 and 5xx are retried: exponential backoff from 1 s, doubling per
 * attempt, capped at 1 h (upload_backoff), or exactly the server's
 * Retry-After (seconds or an HTTP date, capped at 1 day) when it sends one.
 * Any other status (4xx, and 1xx/3xx: redirects are not followed, a report
 * must not be re-posted to a place nobody configured) is permanent: the row
 * becomes "failed" and an alarm event of kind "upload" is recorded for the
 * test.
 *
 * TLS: peer and host verification are always on; ca_file adds a private CA
 * (CURLOPT_CAINFO), otherwise the system's store is used.  The token file
 * must be a regular file with no group or other permission bits (0600 or
 * 0400), else upload_new refuses it; the token is never logged, never put
 * in an error message, and wiped from memory by upload_free.
 *
 * Bounded time: every request is limited to the configured timeout
 * (connect included), and upload_send_due sends at most `max` rows.  The
 * daemon does not call upload_post (it blocks): it drives one upload_xfer at
 * a time through the libcurl multi interface inside its own poll loop
 * (deliver.h), and records the outcome with upload_record, the same rules
 * as upload_send_due.
 *
 * Secrets in messages: a URL may carry credentials (user:password@, a
 * query such as ?api_key=...).  Every message here shows the URL through
 * upload_redact_url: the user info and every query value become "***".
 * The token goes only where upload_token_allowed says.
 *
 * Wording: an attempt's error says what happened, never what comes next
 * ("will retry" is the caller's to say, and only when it is true).
 *
 * A build without libcurl (-Dcurl=disabled, HAVE_CURL 0 in config.h) keeps
 * the functions that need no network (redaction, backoff, upload_record);
 * upload_new then fails with FR_EINVAL and a message saying the build has
 * no upload support, upload_post with FR_EINVAL, and the asynchronous
 * (libcurl multi) functions are not declared.
 *
 * Ownership: upload_new allocates, upload_free frees (accepts NULL). */
#ifndef FR_UPLOAD_H
#define FR_UPLOAD_H

#include <stddef.h>
#include "config.h"
#if HAVE_CURL
#include <curl/curl.h>
#endif
#include "store.h"

#define UPLOAD_BACKOFF_BASE 1.0      /* s */
#define UPLOAD_BACKOFF_MAX  3600.0   /* s */
#define UPLOAD_RETRY_AFTER_MAX 86400.0

struct upload_conf {
	const char *url;          /* http:// or https:// */
	const char *token_file;   /* NULL or "": no Authorization header */
	const char *ca_file;      /* NULL or "": the system's CAs */
	double      timeout;      /* s, per request; <= 0: 10 s */
};

enum upload_verdict { UPLOAD_DELIVERED, UPLOAD_RETRY, UPLOAD_PERMANENT };

struct upload_attempt {
	enum upload_verdict verdict;
	long   http_status;       /* 0 if no response */
	double retry_after;       /* s from now, NaN if the server sent none */
	char   error[256];        /* one line; "" when delivered */
};

struct uploader;

/* Checks the URL scheme and the token file (mode, readable, not empty).
 * Returns 0, FR_EINVAL (bad URL or token file mode; err names the file, its
 * mode and what is expected), FR_EIO, FR_ENOMEM. */
int  upload_new(struct uploader **out, const struct upload_conf *c, char *err, size_t errlen);
void upload_free(struct uploader *u);

/* One POST of payload with the key; fills *a.  Returns 0 (see a->verdict)
 * or FR_ENOMEM / FR_EINVAL. */
int  upload_post(struct uploader *u, const char *key, const char *payload,
		 struct upload_attempt *a);

/* Seconds to wait after the attempts-th failed attempt (1, 2, ...):
 * retry_after if finite and >= 0 (capped), else base * 2^(attempts-1)
 * capped at UPLOAD_BACKOFF_MAX. */
double upload_backoff(int attempts, double retry_after);

/* The asynchronous form: upload_xfer_new builds an easy handle with every
 * option of upload_post (payload is not copied: it must outlive the
 * transfer); the caller runs it (curl_multi_add_handle on
 * upload_xfer_easy) and, once libcurl reports it done with code cc, calls
 * upload_xfer_result to get the verdict, then upload_xfer_free (which
 * detaches nothing: remove the handle from the multi handle first).
 * Returns 0, FR_ENOMEM or FR_EINVAL. */
#if HAVE_CURL
struct upload_xfer;
int   upload_xfer_new(struct uploader *u, const char *key, const char *payload,
		      struct upload_xfer **out);
CURL *upload_xfer_easy(struct upload_xfer *x);
void  upload_xfer_result(struct upload_xfer *x, CURLcode cc, struct upload_attempt *a);
void  upload_xfer_free(struct upload_xfer *x);
#endif

/* 1 if this build can send (libcurl), 0 if not. */
int   upload_supported(void);
#define UPLOAD_UNSUPPORTED "this build has no upload support (configured with -Dcurl=disabled)"

/* The URL as messages show it (user info and query values as ***). */
const char *upload_url_shown(const struct uploader *u);
void  upload_redact_url(const char *url, char *out, size_t len);

/* May the bearer token of the [upload] url `configured` be sent to `url`?
 * Yes only to the same origin (scheme, host, port) and over https, or over
 * http to a loopback host (127.0.0.0/8, ::1, localhost: for tests and a
 * server on the same machine).  1 yes, 0 no. */
int   upload_token_allowed(const char *url, const char *configured);

struct upload_stats {
	size_t tried, delivered, retry, failed;
};

/* Sends up to `max` outbox rows due at Unix time `now` and records each
 * outcome in the store (status, attempts, next attempt, last error; an
 * alarm event on a permanent failure).  A retry's next attempt counts
 * from when the answer came (the later of `now` and the real-time clock
 * after the request).  Returns 0 or the store's error. */
/* Records one attempt's outcome in row o and the store: attempts + 1,
 * status, next attempt at backoff after the later of `now` and the
 * real-time clock (the answer's arrival), last error; an alarm event on a
 * permanent failure. *stats may be NULL.  Returns 0 or the store's error. */
int  upload_record(struct store *st, struct store_outbox *o, const struct upload_attempt *a,
		   double now, struct upload_stats *stats);

int  upload_send_due(struct uploader *u, struct store *st, double now, size_t max,
		     struct upload_stats *stats, char *err, size_t errlen);

#endif
