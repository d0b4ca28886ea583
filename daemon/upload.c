/* upload.c -- POST reports to the lab's server with libcurl; the outbox
 * sender (upload.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <curl/curl.h>
#include "config.h"
#include "err.h"
#include "upload.h"

#define TOKEN_MAX 4096

struct uploader {
	CURL *curl;
	char  url[1024];
	char  ca_file[512];
	char *auth;               /* "Authorization: Bearer ..." or NULL */
	long  timeout_ms;
};

/* The token file: a regular file, no group/other bits, one non-empty line.
 * Messages name the file and its mode, never its content. */
static int
read_token(const char *path, char **auth, char *err, size_t errlen)
{
	struct stat sb;
	char buf[TOKEN_MAX + 2];
	size_t n;
	FILE *fp;

	if ((fp = fopen(path, "r")) == NULL) {
		snprintf(err, errlen, "upload: token_file '%s': %s", path, strerror(errno));
		return FR_EIO;
	}
	if (fstat(fileno(fp), &sb) != 0 || !S_ISREG(sb.st_mode)) {
		snprintf(err, errlen, "upload: token_file '%s': not a regular file", path);
		fclose(fp);
		return FR_EINVAL;
	}
	if ((sb.st_mode & 077) != 0) {
		snprintf(err, errlen, "upload: token_file '%s' has mode %04o: expected 0600 "
			 "(readable by its owner only; chmod 600 '%s')", path,
			 (unsigned)(sb.st_mode & 07777), path);
		fclose(fp);
		return FR_EINVAL;
	}
	n = fread(buf, 1, sizeof buf - 1, fp);
	fclose(fp);
	buf[n] = '\0';
	buf[strcspn(buf, "\r\n")] = '\0';
	if (n > TOKEN_MAX || buf[0] == '\0' || strpbrk(buf, " \t") != NULL) {
		snprintf(err, errlen, "upload: token_file '%s': expected one line holding "
			 "the token (no spaces, at most %d bytes)", path, TOKEN_MAX);
		memset(buf, 0, sizeof buf);
		return FR_EINVAL;
	}
	n = strlen(buf) + sizeof "Authorization: Bearer ";
	if ((*auth = malloc(n)) == NULL) {
		memset(buf, 0, sizeof buf);
		return FR_ENOMEM;
	}
	snprintf(*auth, n, "Authorization: Bearer %s", buf);
	memset(buf, 0, sizeof buf);
	return 0;
}

int
upload_new(struct uploader **out, const struct upload_conf *c, char *err, size_t errlen)
{
	struct uploader *u;
	int rc = FR_ENOMEM;

	if (out == NULL || c == NULL || c->url == NULL)
		return FR_EINVAL;
	*out = NULL;
	if (strncmp(c->url, "http://", 7) != 0 && strncmp(c->url, "https://", 8) != 0) {
		snprintf(err, errlen, "upload: url '%s': expected an http:// or https:// URL", c->url);
		return FR_EINVAL;
	}
	if ((u = calloc(1, sizeof *u)) == NULL)
		goto fail;
	snprintf(u->url, sizeof u->url, "%s", c->url);
	snprintf(u->ca_file, sizeof u->ca_file, "%s", c->ca_file != NULL ? c->ca_file : "");
	u->timeout_ms = c->timeout > 0 ? (long)(c->timeout * 1000.0) : 10000;
	if (c->token_file != NULL && c->token_file[0] != '\0' &&
	    (rc = read_token(c->token_file, &u->auth, err, errlen)) != 0)
		goto fail;
	/* curl_global_init is reference-counted since 7.84 and paired with
	 * the cleanup in upload_free. */
	if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK ||
	    (u->curl = curl_easy_init()) == NULL) {
		rc = FR_ENOMEM;
		goto fail;
	}
	*out = u;
	return 0;
fail:
	if (rc == FR_ENOMEM)
		snprintf(err, errlen, "upload: out of memory setting up the sender");
	if (u != NULL && u->curl == NULL && u->auth != NULL) {
		memset(u->auth, 0, strlen(u->auth));
		free(u->auth);
	}
	free(u);
	return rc;
}

void
upload_free(struct uploader *u)
{
	if (u == NULL)
		return;
	curl_easy_cleanup(u->curl);
	curl_global_cleanup();
	if (u->auth != NULL) {
		memset(u->auth, 0, strlen(u->auth));
		free(u->auth);
	}
	free(u);
}

double
upload_backoff(int attempts, double retry_after)
{
	double d;

	if (isfinite(retry_after) && retry_after >= 0)
		return retry_after < UPLOAD_RETRY_AFTER_MAX ? retry_after : UPLOAD_RETRY_AFTER_MAX;
	if (attempts < 1)
		attempts = 1;
	d = UPLOAD_BACKOFF_BASE * ldexp(1.0, attempts > 30 ? 30 : attempts - 1);
	return d < UPLOAD_BACKOFF_MAX ? d : UPLOAD_BACKOFF_MAX;
}

/* The server's body, first bytes only: enough to quote in a message. */
struct body {
	char   text[160];
	size_t len;
};

static size_t
on_body(char *p, size_t size, size_t nmemb, void *ctx)
{
	struct body *b = ctx;
	size_t n = size * nmemb, room = sizeof b->text - 1 - b->len;
	size_t k = n < room ? n : room;

	memcpy(b->text + b->len, p, k);
	b->len += k;
	b->text[b->len] = '\0';
	return n;
}

/* Printable, one line: a server's body may hold anything. */
static void
one_line(char *s)
{
	for (; *s != '\0'; s++)
		if ((unsigned char)*s < 0x20 || (unsigned char)*s == 0x7f)
			*s = ' ';
}

static int
retryable_curl(CURLcode cc)
{
	return cc != CURLE_UNSUPPORTED_PROTOCOL && cc != CURLE_URL_MALFORMAT &&
	    cc != CURLE_OUT_OF_MEMORY && cc != CURLE_BAD_FUNCTION_ARGUMENT;
}

static void
classify(struct upload_attempt *a, const char *url, const struct body *b)
{
	long s = a->http_status;
	char quote[sizeof b->text];

	snprintf(quote, sizeof quote, "%s", b->text);
	one_line(quote);
	if (s >= 200 && s < 300) {
		a->verdict = UPLOAD_DELIVERED;
		a->error[0] = '\0';
	} else if (s == 408 || s == 429 || (s >= 500 && s < 600)) {
		a->verdict = UPLOAD_RETRY;
		snprintf(a->error, sizeof a->error, "%.120s: HTTP %ld (will retry): %.90s",
			 url, s, quote);
	} else {
		a->verdict = UPLOAD_PERMANENT;
		snprintf(a->error, sizeof a->error, "%.120s: HTTP %ld (refused, not retried): "
			 "%.80s", url, s, quote);
	}
}

/* Every option of one POST: the handle is reset first, so nothing of the
 * previous request (headers, the token) carries over. */
static void
set_options(const struct uploader *u, CURL *c, const char *payload,
	    struct curl_slist *h, struct body *b, char *ebuf)
{
	curl_easy_reset(c);
	curl_easy_setopt(c, CURLOPT_URL, u->url);
	curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
	curl_easy_setopt(c, CURLOPT_NOPROXY, "localhost,127.0.0.1,::1");
	curl_easy_setopt(c, CURLOPT_POST, 1L);
	curl_easy_setopt(c, CURLOPT_POSTFIELDS, payload);
	curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, (curl_off_t)strlen(payload));
	curl_easy_setopt(c, CURLOPT_HTTPHEADER, h);
	curl_easy_setopt(c, CURLOPT_USERAGENT, "fracrig/" FRACRIG_VERSION);
	curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, u->timeout_ms);
	curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, u->timeout_ms);
	curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
	curl_easy_setopt(c, CURLOPT_FOLLOWLOCATION, 0L);
	curl_easy_setopt(c, CURLOPT_SSL_VERIFYPEER, 1L);
	curl_easy_setopt(c, CURLOPT_SSL_VERIFYHOST, 2L);
	if (u->ca_file[0] != '\0')
		curl_easy_setopt(c, CURLOPT_CAINFO, u->ca_file);
	curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_body);
	curl_easy_setopt(c, CURLOPT_WRITEDATA, b);
	curl_easy_setopt(c, CURLOPT_ERRORBUFFER, ebuf);
}

int
upload_post(struct uploader *u, const char *key, const char *payload,
	    struct upload_attempt *a)
{
	struct curl_slist *h = NULL, *t;
	struct body b = { .len = 0 };
	char kh[160], ebuf[CURL_ERROR_SIZE] = "";
	curl_off_t ra = 0;
	CURLcode cc;
	CURL *c;

	if (u == NULL || key == NULL || payload == NULL || a == NULL)
		return FR_EINVAL;
	memset(a, 0, sizeof *a);
	a->retry_after = NAN;
	b.text[0] = '\0';
	snprintf(kh, sizeof kh, "Idempotency-Key: %s", key);
	const char *hdr[] = { "Content-Type: application/json", "Expect:", kh, u->auth };
	for (size_t i = 0; i < sizeof hdr / sizeof hdr[0]; i++) {
		if (hdr[i] == NULL)
			continue;
		if ((t = curl_slist_append(h, hdr[i])) == NULL) {
			curl_slist_free_all(h);
			return FR_ENOMEM;
		}
		h = t;
	}
	c = u->curl;
	set_options(u, c, payload, h, &b, ebuf);
	cc = curl_easy_perform(c);
	/* the headers hold the token: drop them from the handle before freeing */
	curl_easy_setopt(c, CURLOPT_HTTPHEADER, NULL);
	curl_easy_setopt(c, CURLOPT_ERRORBUFFER, NULL);
	curl_slist_free_all(h);
	if (cc != CURLE_OK) {
		a->verdict = retryable_curl(cc) ? UPLOAD_RETRY : UPLOAD_PERMANENT;
		snprintf(a->error, sizeof a->error, "%.120s: %.110s%s", u->url,
			 ebuf[0] != '\0' ? ebuf : curl_easy_strerror(cc),
			 a->verdict == UPLOAD_RETRY ? " (will retry)" : "");
		return 0;
	}
	curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &a->http_status);
	if (curl_easy_getinfo(c, CURLINFO_RETRY_AFTER, &ra) == CURLE_OK && ra > 0)
		a->retry_after = (double)ra;
	classify(a, u->url, &b);
	return 0;
}

static double
real_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Sends one row and records the outcome. */
static int
send_one(struct uploader *u, struct store *st, struct store_outbox *o, double now,
	 struct upload_stats *stats)
{
	struct upload_attempt a;
	int rc;

	if ((rc = upload_post(u, o->key, o->payload, &a)) != 0)
		return rc;
	/* The backoff and a Retry-After count from the answer, not from the
	 * caller's `now` taken before the request: a slow server, a timeout
	 * or a loaded machine would otherwise eat into the wait the server
	 * asked for (and a long batch would age every later row's `now`). */
	now = fmax(now, real_now());
	o->attempts++;
	o->http_status = (int)a.http_status;
	snprintf(o->last_error, sizeof o->last_error, "%s", a.error);
	stats->tried++;
	switch (a.verdict) {
	case UPLOAD_DELIVERED:
		snprintf(o->status, sizeof o->status, "delivered");
		stats->delivered++;
		break;
	case UPLOAD_RETRY:
		o->next_attempt = now + upload_backoff(o->attempts, a.retry_after);
		stats->retry++;
		break;
	case UPLOAD_PERMANENT:
		snprintf(o->status, sizeof o->status, "failed");
		stats->failed++;
		if ((rc = store_event(st, o->test_id, NAN, "alarm", "upload",
				      "report %s not delivered: %s", o->key, a.error)) != 0)
			return rc;
		break;
	}
	return store_outbox_update(st, o);
}

int
upload_send_due(struct uploader *u, struct store *st, double now, size_t max,
		struct upload_stats *stats, char *err, size_t errlen)
{
	struct upload_stats dummy;
	struct store_outbox *v = NULL;
	size_t n = 0;
	int rc;

	if (u == NULL || st == NULL)
		return FR_EINVAL;
	if (stats == NULL)
		stats = &dummy;
	memset(stats, 0, sizeof *stats);
	if ((rc = store_outbox_list(st, STORE_OUTBOX_DUE, now, &v, &n)) != 0)
		goto out;
	for (size_t i = 0; i < n && i < max; i++)
		if ((rc = send_one(u, st, &v[i], now, stats)) != 0)
			goto out;
out:
	if (rc != 0)
		snprintf(err, errlen, "%s", rc == FR_ENOMEM ? "upload: out of memory" :
			 store_errmsg(st));
	store_outbox_free(v, n);
	return rc;
}
