/* upload.c -- POST reports to the lab's server with libcurl; the outbox
 * sender (upload.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "config.h"
#include "err.h"
#include "upload.h"
#include "fileio.h"
#include "util.h"

#define TOKEN_MAX 4096

/* ---- URLs: redaction, origins ---- */

void
upload_redact_url(const char *url, char *out, size_t len)
{
	const char *p = url, *auth, *end, *at;
	size_t k = 0;
	int in_query = 0, in_value = 0;

	if (len == 0)
		return;
	out[0] = '\0';
	if (url == NULL)
		return;
#define PUT(c) do { if (k + 1 < len) out[k++] = (c); } while (0)
#define PUTS(s) do { for (const char *q_ = (s); *q_; q_++) PUT(*q_); } while (0)
	/* the authority: after "scheme://", up to the first / ? or # */
	auth = strstr(url, "://");
	auth = auth != NULL ? auth + 3 : url;
	end = auth + strcspn(auth, "/?#");
	for (; p < auth; p++)
		PUT(*p);
	/* user info: everything before the last '@' of the authority */
	at = NULL;
	for (const char *q = auth; q < end; q++)
		if (*q == '@')
			at = q;
	if (at != NULL) {
		PUTS("***");
		p = at;
	}
	for (; *p != '\0'; p++) {
		if (*p == '#') {                /* a fragment may hold a token too */
			PUTS("#***");
			break;
		}
		if (!in_query && *p == '?') {
			in_query = 1;
			PUT('?');
			continue;
		}
		if (in_query) {
			if (*p == '&' || *p == ';') {
				in_value = 0;
				PUT(*p);
			} else if (*p == '=' && !in_value) {
				in_value = 1;
				PUTS("=***");
			} else if (!in_value) {
				PUT(*p);
			}
			continue;
		}
		PUT(*p);
	}
	out[k] = '\0';
#undef PUT
#undef PUTS
}

int
upload_supported(void)
{
	return HAVE_CURL;
}

#if HAVE_CURL
/* Scheme, host (lower case, no brackets) and port of url; 0 or -1. */
static int
origin(const char *url, char *scheme, size_t sl, char *host, size_t hl, long *port)
{
	CURLU *h = curl_url();
	char *sc = NULL, *ho = NULL, *po = NULL;
	int rc = -1;

	if (h == NULL)
		return -1;
	if (curl_url_set(h, CURLUPART_URL, url, 0) == CURLUE_OK &&
	    curl_url_get(h, CURLUPART_SCHEME, &sc, 0) == CURLUE_OK &&
	    curl_url_get(h, CURLUPART_HOST, &ho, 0) == CURLUE_OK &&
	    curl_url_get(h, CURLUPART_PORT, &po, CURLU_DEFAULT_PORT) == CURLUE_OK) {
		const char *hp = ho;
		size_t n;

		if (hp[0] == '[')
			hp++;
		snprintf(host, hl, "%s", hp);
		n = strlen(host);
		if (n > 0 && host[n - 1] == ']')
			host[n - 1] = '\0';
		for (char *c = host; *c; c++)
			if (*c >= 'A' && *c <= 'Z')
				*c = (char)(*c - 'A' + 'a');
		snprintf(scheme, sl, "%s", sc);
		for (char *c = scheme; *c; c++)
			if (*c >= 'A' && *c <= 'Z')
				*c = (char)(*c - 'A' + 'a');
		*port = strtol(po, NULL, 10);
		rc = 0;
	}
	curl_free(sc);
	curl_free(ho);
	curl_free(po);
	curl_url_cleanup(h);
	return rc;
}

static int
loopback(const char *host)
{
	return strcmp(host, "localhost") == 0 || strcmp(host, "::1") == 0 ||
	    strncmp(host, "127.", 4) == 0;
}

/* May a bearer token travel to url at all (https, or http on loopback)? */
static int
token_transport_ok(const char *url)
{
	char sc[16], host[256];
	long port;

	if (origin(url, sc, sizeof sc, host, sizeof host, &port) < 0)
		return 0;
	return strcmp(sc, "https") == 0 || (strcmp(sc, "http") == 0 && loopback(host));
}

int
upload_token_allowed(const char *url, const char *configured)
{
	char s1[16], s2[16], h1[256], h2[256];
	long p1, p2;

	if (url == NULL || configured == NULL || configured[0] == '\0' ||
	    origin(url, s1, sizeof s1, h1, sizeof h1, &p1) < 0 ||
	    origin(configured, s2, sizeof s2, h2, sizeof h2, &p2) < 0)
		return 0;
	return strcmp(s1, s2) == 0 && strcmp(h1, h2) == 0 && p1 == p2 &&
	    token_transport_ok(url);
}

struct uploader {
	char  url[1024];
	char  shown[1024];        /* url redacted, for messages */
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
	char msg[FR_ERRLEN];
	size_t n;
	FILE *fp;
	int rc;

	if ((fp = fio_fopen_regular(path, "a file holding the token", &rc, msg, sizeof msg)) == NULL) {
		size_t pl = strlen(path);   /* msg is "PATH: why" */
		snprintf(err, errlen, "upload: token_file '%s': %s", path,
			 strncmp(msg, path, pl) == 0 && msg[pl] == ':' ? msg + pl + 2 : msg);
		return rc == FR_EINVAL ? FR_EINVAL : FR_EIO;
	}
	if (fstat(fileno(fp), &sb) != 0) {
		snprintf(err, errlen, "upload: token_file '%s': %s", path, strerror(errno));
		fclose(fp);
		return FR_EIO;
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
	if ((u = calloc(1, sizeof *u)) == NULL)
		goto fail;
	snprintf(u->url, sizeof u->url, "%s", c->url);
	upload_redact_url(c->url, u->shown, sizeof u->shown);
	if (strncmp(c->url, "http://", 7) != 0 && strncmp(c->url, "https://", 8) != 0) {
		snprintf(err, errlen, "upload: url '%s': expected an http:// or https:// URL", u->shown);
		free(u);
		return FR_EINVAL;
	}
	/* A bearer token over plain http can be read by anyone on the path. */
	if (c->token_file != NULL && c->token_file[0] != '\0' && !token_transport_ok(c->url)) {
		snprintf(err, errlen, "upload: url '%s': a token_file is set, and the token would "
			 "travel in clear text: expected https:// (plain http only to a loopback "
			 "host)", u->shown);
		free(u);
		return FR_EINVAL;
	}
	snprintf(u->ca_file, sizeof u->ca_file, "%s", c->ca_file != NULL ? c->ca_file : "");
	u->timeout_ms = c->timeout > 0 ? (long)(c->timeout * 1000.0) : 10000;
	if (c->token_file != NULL && c->token_file[0] != '\0' &&
	    (rc = read_token(c->token_file, &u->auth, err, errlen)) != 0)
		goto fail;
	/* curl_global_init is reference-counted since 7.84 and paired with
	 * the cleanup in upload_free. */
	if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK) {
		rc = FR_ENOMEM;
		goto fail;
	}
	*out = u;
	return 0;
fail:
	if (rc == FR_ENOMEM)
		snprintf(err, errlen, "upload: out of memory setting up the sender");
	if (u != NULL && u->auth != NULL) {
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
	curl_global_cleanup();
	if (u->auth != NULL) {
		memset(u->auth, 0, strlen(u->auth));
		free(u->auth);
	}
	free(u);
}
#endif /* HAVE_CURL */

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

#if HAVE_CURL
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

const char *
upload_url_shown(const struct uploader *u)
{
	return u != NULL ? u->shown : "";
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
		snprintf(a->error, sizeof a->error, "%.120s: HTTP %ld: %.100s",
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

struct upload_xfer {
	const struct uploader *u;
	CURL  *easy;
	struct curl_slist *h;
	struct body b;
	char   ebuf[CURL_ERROR_SIZE];
};

void
upload_xfer_free(struct upload_xfer *x)
{
	if (x == NULL)
		return;
	if (x->easy != NULL)
		curl_easy_cleanup(x->easy);
	/* the headers hold the token: wipe before freeing */
	for (struct curl_slist *t = x->h; t != NULL; t = t->next)
		memset(t->data, 0, strlen(t->data));
	curl_slist_free_all(x->h);
	free(x);
}

int
upload_xfer_new(struct uploader *u, const char *key, const char *payload,
		struct upload_xfer **out)
{
	struct upload_xfer *x;
	char kh[160];

	if (u == NULL || key == NULL || payload == NULL || out == NULL)
		return FR_EINVAL;
	*out = NULL;
	if ((x = calloc(1, sizeof *x)) == NULL)
		return FR_ENOMEM;
	x->u = u;
	snprintf(kh, sizeof kh, "Idempotency-Key: %s", key);
	const char *hdr[] = { "Content-Type: application/json", "Expect:", kh, u->auth };
	for (size_t i = 0; i < sizeof hdr / sizeof hdr[0]; i++) {
		struct curl_slist *t;

		if (hdr[i] == NULL)
			continue;
		if ((t = curl_slist_append(x->h, hdr[i])) == NULL) {
			upload_xfer_free(x);
			return FR_ENOMEM;
		}
		x->h = t;
	}
	if ((x->easy = curl_easy_init()) == NULL) {
		upload_xfer_free(x);
		return FR_ENOMEM;
	}
	set_options(u, x->easy, payload, x->h, &x->b, x->ebuf);
	curl_easy_setopt(x->easy, CURLOPT_PRIVATE, x);
	*out = x;
	return 0;
}

CURL *
upload_xfer_easy(struct upload_xfer *x)
{
	return x != NULL ? x->easy : NULL;
}

void
upload_xfer_result(struct upload_xfer *x, CURLcode cc, struct upload_attempt *a)
{
	curl_off_t ra = 0;

	memset(a, 0, sizeof *a);
	a->retry_after = NAN;
	if (cc != CURLE_OK) {
		a->verdict = retryable_curl(cc) ? UPLOAD_RETRY : UPLOAD_PERMANENT;
		snprintf(a->error, sizeof a->error, "%.120s: %.120s", x->u->shown,
			 x->ebuf[0] != '\0' ? x->ebuf : curl_easy_strerror(cc));
		one_line(a->error);
		return;
	}
	curl_easy_getinfo(x->easy, CURLINFO_RESPONSE_CODE, &a->http_status);
	if (curl_easy_getinfo(x->easy, CURLINFO_RETRY_AFTER, &ra) == CURLE_OK && ra > 0)
		a->retry_after = (double)ra;
	classify(a, x->u->shown, &x->b);
}

int
upload_post(struct uploader *u, const char *key, const char *payload,
	    struct upload_attempt *a)
{
	struct upload_xfer *x;
	CURLcode cc;
	int rc;

	if (a == NULL)
		return FR_EINVAL;
	if ((rc = upload_xfer_new(u, key, payload, &x)) != 0)
		return rc;
	cc = curl_easy_perform(x->easy);
	upload_xfer_result(x, cc, a);
	upload_xfer_free(x);
	return 0;
}
#else /* !HAVE_CURL: what needs no network is above and below */

int
upload_token_allowed(const char *url, const char *configured)
{
	(void)url;
	(void)configured;
	return 0;
}

int
upload_new(struct uploader **out, const struct upload_conf *c, char *err, size_t errlen)
{
	(void)c;
	if (out != NULL)
		*out = NULL;
	snprintf(err, errlen, "upload: %s", UPLOAD_UNSUPPORTED);
	return FR_EINVAL;
}

void
upload_free(struct uploader *u)
{
	(void)u;                /* upload_new never makes one */
}

const char *
upload_url_shown(const struct uploader *u)
{
	(void)u;
	return "";
}

int
upload_post(struct uploader *u, const char *key, const char *payload,
	    struct upload_attempt *a)
{
	(void)u;
	(void)key;
	(void)payload;
	if (a != NULL) {
		memset(a, 0, sizeof *a);
		a->verdict = UPLOAD_PERMANENT;
		a->retry_after = NAN;
		snprintf(a->error, sizeof a->error, "%s", UPLOAD_UNSUPPORTED);
	}
	return FR_EINVAL;
}
#endif /* HAVE_CURL */

int
upload_record(struct store *st, struct store_outbox *o, const struct upload_attempt *a,
	      double now, struct upload_stats *stats)
{
	struct upload_stats dummy;
	int rc;

	if (st == NULL || o == NULL || a == NULL)
		return FR_EINVAL;
	if (stats == NULL)
		stats = &dummy;
	/* The backoff and a Retry-After count from the answer, not from the
	 * caller's `now` taken before the request: a slow server, a timeout
	 * or a loaded machine would otherwise eat into the wait the server
	 * asked for (and a long batch would age every later row's `now`). */
	now = fmax(now, fr_wall_s());
	o->attempts++;
	o->http_status = (int)a->http_status;
	snprintf(o->last_error, sizeof o->last_error, "%s", a->error);
	stats->tried++;
	switch (a->verdict) {
	case UPLOAD_DELIVERED:
		snprintf(o->status, sizeof o->status, "delivered");
		stats->delivered++;
		break;
	case UPLOAD_RETRY:
		o->next_attempt = now + upload_backoff(o->attempts, a->retry_after);
		stats->retry++;
		break;
	case UPLOAD_PERMANENT:
		snprintf(o->status, sizeof o->status, "failed");
		stats->failed++;
		if ((rc = store_event(st, o->test_id, NAN, "alarm", "upload",
				      "report %s not delivered: %s", o->key, a->error)) != 0)
			return rc;
		break;
	}
	return store_outbox_update(st, o);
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
	return upload_record(st, o, &a, now, stats);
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
