/* deliver.c -- the outbox sender on libcurl's multi interface, driven by
 * the daemon's poll loop (deliver.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "config.h"
#include "deliver.h"
#include "err.h"
#include "log.h"
#include "upload.h"
#include "util.h"

#if HAVE_CURL
#include <curl/curl.h>

/* How often the outbox is looked at when nothing is known to be due: new
 * rows appear when a test completes (deliver_kick), but a row may also be
 * re-queued by hand in the database. */
#define RECHECK_S 1.0

struct dsock {
	curl_socket_t fd;
	int           what;     /* CURL_POLL_IN / OUT / INOUT */
};

struct deliver {
	struct uploader    *u;
	struct store       *st;
	CURLM              *multi;
	struct dsock        socks[DELIVER_MAX_FDS];
	size_t              nsocks;
	double              timer_at;   /* monotonic s libcurl wants a call; NaN: none */
	struct upload_xfer *x;          /* the transfer in flight, or NULL */
	struct store_outbox row;        /* its row (owns the payload x posts) */
	double              next_check; /* wall s: look at the outbox again */
	char                last_error[256];
};

/* libcurl: watch fd for `what`, or stop watching it. */
static int
on_socket(CURL *e, curl_socket_t fd, int what, void *user, void *sockp)
{
	struct deliver *d = user;
	size_t i;

	(void)e;
	(void)sockp;
	for (i = 0; i < d->nsocks && d->socks[i].fd != fd; i++)
		;
	if (what == CURL_POLL_REMOVE) {
		if (i < d->nsocks)
			d->socks[i] = d->socks[--d->nsocks];
		return 0;
	}
	if (i == d->nsocks) {
		if (d->nsocks == DELIVER_MAX_FDS) {
			log_warnx("upload: libcurl wants more than %d sockets", DELIVER_MAX_FDS);
			return -1;      /* libcurl fails the transfer: it is retried */
		}
		d->nsocks++;
	}
	d->socks[i].fd = fd;
	d->socks[i].what = what;
	return 0;
}

/* libcurl: call curl_multi_socket_action(TIMEOUT) in ms ms (-1: never). */
static int
on_timer(CURLM *m, long ms, void *user)
{
	struct deliver *d = user;

	(void)m;
	d->timer_at = ms < 0 ? NAN : fr_mono_s() + (double)ms / 1000.0;
	return 0;
}

int
deliver_new(struct deliver **out, const struct rigconf *c, struct store *st,
	    char *err, size_t errlen)
{
	struct upload_conf uc = { c->upload_url, c->upload_token_file, c->upload_ca_file,
				  c->upload_timeout };
	struct store_outbox_summary sum;
	struct deliver *d;
	int rc;

	*out = NULL;
	if (c->upload_url[0] == '\0')
		return 0;
	if ((d = calloc(1, sizeof *d)) == NULL) {
		snprintf(err, errlen, "upload: out of memory");
		return FR_ENOMEM;
	}
	if ((rc = upload_new(&d->u, &uc, err, errlen)) != 0) {
		free(d);
		return rc;
	}
	if ((d->multi = curl_multi_init()) == NULL) {
		upload_free(d->u);
		free(d);
		snprintf(err, errlen, "upload: out of memory");
		return FR_ENOMEM;
	}
	curl_multi_setopt(d->multi, CURLMOPT_SOCKETFUNCTION, on_socket);
	curl_multi_setopt(d->multi, CURLMOPT_SOCKETDATA, d);
	curl_multi_setopt(d->multi, CURLMOPT_TIMERFUNCTION, on_timer);
	curl_multi_setopt(d->multi, CURLMOPT_TIMERDATA, d);
	d->st = st;
	d->timer_at = NAN;
	/* After a restart, status shows the error the last daemon saw. */
	if (store_outbox_summary(st, &sum) == 0)
		snprintf(d->last_error, sizeof d->last_error, "%s", sum.last_error);
	*out = d;
	return 0;
}

static void
end_transfer(struct deliver *d)
{
	if (d->x != NULL) {
		curl_multi_remove_handle(d->multi, upload_xfer_easy(d->x));
		upload_xfer_free(d->x);
		d->x = NULL;
	}
	free(d->row.payload);
	memset(&d->row, 0, sizeof d->row);
}

void
deliver_free(struct deliver *d)
{
	if (d == NULL)
		return;
	end_transfer(d);
	curl_multi_cleanup(d->multi);
	upload_free(d->u);
	free(d);
}

size_t
deliver_pollfds(const struct deliver *d, struct pollfd *pfd, size_t max)
{
	size_t k = 0;

	if (d == NULL)
		return 0;
	for (size_t i = 0; i < d->nsocks && k < max; i++) {
		pfd[k].fd = d->socks[i].fd;
		pfd[k].events = (short)(((d->socks[i].what & CURL_POLL_IN) ? POLLIN : 0) |
					((d->socks[i].what & CURL_POLL_OUT) ? POLLOUT : 0));
		pfd[k].revents = 0;
		k++;
	}
	return k;
}

static int
ms_until(double dt)
{
	if (dt <= 0)
		return 0;
	if (dt > 3600)
		return 3600 * 1000;
	return (int)ceil(dt * 1000.0);
}

int
deliver_timeout(const struct deliver *d, int caller_ms)
{
	int ms = -1;

	if (d == NULL)
		return caller_ms;
	if (d->x != NULL) {
		if (isfinite(d->timer_at))
			ms = ms_until(d->timer_at - fr_mono_s());
	} else {
		ms = ms_until(d->next_check - fr_wall_s());
	}
	if (ms < 0)
		return caller_ms;
	return caller_ms < 0 || ms < caller_ms ? ms : caller_ms;
}

void
deliver_kick(struct deliver *d)
{
	if (d != NULL)
		d->next_check = 0;
}

/* A transfer ended: its verdict into the row and the log. */
static void
finished(struct deliver *d, CURLcode cc)
{
	struct upload_attempt a;
	double now = fr_wall_s();

	upload_xfer_result(d->x, cc, &a);
	if (upload_record(d->st, &d->row, &a, now, NULL) < 0)
		log_warnx("upload: recording the attempt of %s: %s", d->row.key,
			  store_errmsg(d->st));
	switch (a.verdict) {
	case UPLOAD_DELIVERED:
		log_info("upload: test %lld delivered to %s (HTTP %ld, Idempotency-Key %s)",
			 (long long)d->row.test_id, upload_url_shown(d->u), a.http_status,
			 d->row.key);
		d->last_error[0] = '\0';
		d->next_check = 0;      /* the next row, at once */
		break;
	case UPLOAD_RETRY:
		log_warnx("upload: test %lld: %s; attempt %d, next in %.0f s",
			  (long long)d->row.test_id, a.error, d->row.attempts,
			  d->row.next_attempt - now);
		snprintf(d->last_error, sizeof d->last_error, "%s", a.error);
		d->next_check = 0;      /* other rows may be due */
		break;
	case UPLOAD_PERMANENT:
		log_warnx("upload: test %lld: %s; not retried (the row is marked failed)",
			  (long long)d->row.test_id, a.error);
		snprintf(d->last_error, sizeof d->last_error, "%s", a.error);
		d->next_check = 0;
		break;
	}
	end_transfer(d);
}

/* Nothing in flight and time to look: start the first due row. */
static void
start_due(struct deliver *d)
{
	struct store_outbox_summary sum;
	struct store_outbox *v = NULL;
	double now = fr_wall_s();
	size_t n = 0;
	int rc;

	if (now < d->next_check)
		return;
	d->next_check = now + RECHECK_S;
	/* the cheap query first: the full list carries every payload */
	if (store_outbox_summary(d->st, &sum) < 0) {
		log_warnx("upload: %s", store_errmsg(d->st));
		return;
	}
	if (sum.pending == 0)
		return;
	if (!(sum.next_attempt <= now)) {
		if (sum.next_attempt < d->next_check)
			d->next_check = sum.next_attempt;
		return;
	}
	if (store_outbox_list(d->st, STORE_OUTBOX_DUE, now, &v, &n) < 0) {
		log_warnx("upload: %s", store_errmsg(d->st));
		return;
	}
	if (n > 0) {
		d->row = v[0];          /* takes the payload */
		v[0].payload = NULL;
		if ((rc = upload_xfer_new(d->u, d->row.key, d->row.payload, &d->x)) != 0 ||
		    curl_multi_add_handle(d->multi, upload_xfer_easy(d->x)) != CURLM_OK) {
			log_warnx("upload: cannot start sending %s: %s", d->row.key,
				  rc != 0 ? fr_strerror(rc) : "libcurl refused the transfer");
			end_transfer(d);
		} else {
			log_debug("upload: sending %s (attempt %d)", d->row.key, d->row.attempts + 1);
		}
	}
	store_outbox_free(v, n);
}

void
deliver_process(struct deliver *d, const struct pollfd *pfd, size_t n)
{
	int running = 0;
	CURLMsg *m;
	int left;

	if (d == NULL)
		return;
	if (d->x != NULL) {
		for (size_t i = 0; i < n; i++) {
			int ev = 0;

			if (pfd[i].revents == 0)
				continue;
			if (pfd[i].revents & (POLLIN | POLLHUP))
				ev |= CURL_CSELECT_IN;
			if (pfd[i].revents & POLLOUT)
				ev |= CURL_CSELECT_OUT;
			if (pfd[i].revents & (POLLERR | POLLNVAL))
				ev |= CURL_CSELECT_ERR;
			curl_multi_socket_action(d->multi, pfd[i].fd, ev, &running);
		}
		if (isfinite(d->timer_at) && fr_mono_s() >= d->timer_at) {
			d->timer_at = NAN;
			curl_multi_socket_action(d->multi, CURL_SOCKET_TIMEOUT, 0, &running);
		}
		while (d->x != NULL && (m = curl_multi_info_read(d->multi, &left)) != NULL)
			if (m->msg == CURLMSG_DONE)
				finished(d, m->data.result);
	}
	if (d->x == NULL) {
		start_due(d);
		/* a new transfer starts at once: libcurl's timer says when */
		if (d->x != NULL)
			curl_multi_socket_action(d->multi, CURL_SOCKET_TIMEOUT, 0, &running);
	}
}

json_t *
deliver_status(struct deliver *d)
{
	struct store_outbox_summary sum;
	json_t *next;

	if (d == NULL || store_outbox_summary(d->st, &sum) < 0)
		return NULL;
	next = isfinite(sum.next_attempt) ? json_real(fmax(sum.next_attempt - fr_wall_s(), 0))
					  : json_null();
	return json_pack("{s:s, s:I, s:I, s:I, s:b, s:o, s:s}",
			 "url", upload_url_shown(d->u),
			 "pending", (json_int_t)sum.pending, "delivered", (json_int_t)sum.delivered,
			 "failed", (json_int_t)sum.failed, "in_flight", d->x != NULL,
			 "next_attempt_in_s", next,
			 "last_error", d->last_error[0] != '\0' ? d->last_error : sum.last_error);
}
#else /* !HAVE_CURL: a build without upload support never has a sender */

int
deliver_new(struct deliver **out, const struct rigconf *c, struct store *st,
	    char *err, size_t errlen)
{
	(void)st;
	*out = NULL;
	if (c->upload_url[0] == '\0')
		return 0;
	/* rigconf_load refuses the [upload] url first; this is a second line */
	snprintf(err, errlen, "upload: %s", UPLOAD_UNSUPPORTED);
	return FR_EINVAL;
}

void
deliver_free(struct deliver *d)
{
	(void)d;
}

size_t
deliver_pollfds(const struct deliver *d, struct pollfd *pfd, size_t max)
{
	(void)d;
	(void)pfd;
	(void)max;
	return 0;
}

int
deliver_timeout(const struct deliver *d, int caller_ms)
{
	(void)d;
	return caller_ms;
}

void
deliver_process(struct deliver *d, const struct pollfd *pfd, size_t n)
{
	(void)d;
	(void)pfd;
	(void)n;
}

void
deliver_kick(struct deliver *d)
{
	(void)d;
}

json_t *
deliver_status(struct deliver *d)
{
	(void)d;
	return NULL;
}
#endif /* HAVE_CURL */
