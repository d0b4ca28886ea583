/* dem_cache.c -- the pack cache (dem_cache.h). */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "dem_cache.h"
#include "err.h"

#define MAGIC "FRPACK01"
#define MAGIC_CLOSED "FRCLOS01"

static uint64_t
fnv1a(const void *buf, size_t n, uint64_t h)
{
	const unsigned char *p = buf;

	for (size_t i = 0; i < n; i++) {
		h ^= p[i];
		h *= 0x100000001b3u;
	}
	return h;
}

#define FNV0 0xcbf29ce484222325u

int
dem_cache_default_dir(char *out, size_t outlen)
{
	const char *x = getenv("XDG_CACHE_HOME"), *h = getenv("HOME");
	int k;

	if (x && x[0] == '/')
		k = snprintf(out, outlen, "%s/fracrig/packs", x);
	else if (h && h[0])
		k = snprintf(out, outlen, "%s/.cache/fracrig/packs", h);
	else
		return FR_ENOTFOUND;
	return k < 0 || (size_t)k >= outlen ? FR_ERANGE : 0;
}

int
dem_cache_key(const struct dem_packing_spec *s, char *key, size_t keylen)
{
	size_t o = 0;
	int k;

#define PUT(...) do { \
		k = snprintf(key + o, keylen - o, __VA_ARGS__); \
		if (k < 0 || (size_t)k >= keylen - o) \
			return FR_ERANGE; \
		o += (size_t)k; \
	} while (0)
	PUT("%s\ncompiler %s\ndouble %zu endian %u\n", DEM_PACK_CODE_VERSION,
#ifdef __VERSION__
	    __VERSION__,
#else
	    "unknown",
#endif
	    sizeof(double), (unsigned)(*(const unsigned char *)&(const uint32_t){ 1 }));
	PUT("lo %a %a %a\nhi %a %a %a\nperiodic %d %d %d\nphi %a\n", s->lo[0], s->lo[1],
	    s->lo[2], s->hi[0], s->hi[1], s->hi[2], s->periodic[0] != 0, s->periodic[1] != 0,
	    s->periodic[2] != 0, s->phi);
	PUT("sizes %a %a psd %d\n", s->sizes.d_min, s->sizes.d_max,
	    s->sizes.psd_d ? s->sizes.psd_n : 0);
	for (int i = 0; s->sizes.psd_d && i < s->sizes.psd_n; i++)
		PUT("psd %a %a\n", s->sizes.psd_d[i], s->sizes.psd_f[i]);
	PUT("tol %a max_iter %ld seed %llu\n", s->tol, s->max_iter,
	    (unsigned long long)s->seed);
#undef PUT
	return 0;
}

static int
corrupt(char *err, size_t errlen, const char *path, const char *why)
{
	snprintf(err, errlen, "dem cache: %s: corrupt (%s); delete it to rebuild the pack",
		 path, why);
	return FR_EPARSE;
}

/* The file of key in dir, named prefix-<hash>.bin. */
static int
cache_path(const char *dir, const char *prefix, const char *key, char *out, size_t outlen)
{
	size_t n = strlen(key);
	uint64_t a = fnv1a(key, n, FNV0), b = fnv1a(key, n, 0x84222325cbf29ce4u ^ n);
	int k = snprintf(out, outlen, "%s/%s-%016llx%016llx.bin", dir, prefix,
			 (unsigned long long)a, (unsigned long long)b);

	return k < 0 || (size_t)k >= outlen ? FR_ERANGE : 0;
}

/* The one file layout of both caches: magic (8 bytes), the key (length,
 * text), n, nmeta 8-byte fields (fixed by the magic), the four arrays of
 * n doubles, the FNV-1a checksum of all the bytes before it.  Loads into
 * meta and p (zeroed first); the codes of dem_cache_load. */
static int
file_load(const char *path, const char *magic, const char *key, void *meta, size_t nmeta,
	  struct dem_packing *p, char *err, size_t errlen)
{
	unsigned char *buf = NULL;
	size_t len, o = 0, klen = strlen(key);
	uint64_t kl, n, sum;
	long sz;
	FILE *f;
	int rc;

	memset(p, 0, sizeof(*p));
	if (!(f = fopen(path, "rb"))) {
		if (errno == ENOENT)
			return FR_ENOTFOUND;
		snprintf(err, errlen, "dem cache: %s: %s", path, strerror(errno));
		return FR_EIO;
	}
	if (fseek(f, 0, SEEK_END) != 0 || (sz = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
		fclose(f);
		snprintf(err, errlen, "dem cache: %s: cannot size the file", path);
		return FR_EIO;
	}
	len = (size_t)sz;
	if (!(buf = malloc(len + 1))) {
		fclose(f);
		return FR_ENOMEM;
	}
	if (fread(buf, 1, len, f) != len) {
		fclose(f);
		free(buf);
		snprintf(err, errlen, "dem cache: %s: read failed", path);
		return FR_EIO;
	}
	fclose(f);
#define TAKE(dst, size) do { \
		if (len - o < (size)) { rc = corrupt(err, errlen, path, "truncated"); goto out; } \
		memcpy((dst), buf + o, (size)); \
		o += (size); \
	} while (0)
	if (len < 8 + 8 || memcmp(buf, magic, 8) != 0) {
		rc = corrupt(err, errlen, path, "not a pack file: bad magic");
		goto out;
	}
	/* the checksum first: any damaged byte anywhere is refused */
	memcpy(&sum, buf + len - 8, 8);
	if (fnv1a(buf, len - 8, FNV0) != sum) {
		rc = corrupt(err, errlen, path, "checksum mismatch");
		goto out;
	}
	len -= 8;
	o = 8;
	TAKE(&kl, 8);
	if (kl > len - o) {
		rc = corrupt(err, errlen, path, "key length past the end");
		goto out;
	}
	if (kl != klen || memcmp(buf + o, key, klen) != 0) {
		rc = FR_ENOTFOUND;   /* another pack's file under the same hash */
		goto out;
	}
	o += klen;
	TAKE(&n, 8);
	TAKE(meta, 8 * nmeta);
	if (n == 0 || n > ((uint64_t)1 << 31) || (len - o) != 4 * 8 * n) {
		rc = corrupt(err, errlen, path, "grain count does not match the file's size");
		goto out;
	}
	p->n = (size_t)n;
	double **arr[4] = { &p->x, &p->y, &p->z, &p->r };
	for (int a = 0; a < 4; a++) {
		if (!(*arr[a] = malloc(p->n * sizeof(double)))) {
			rc = FR_ENOMEM;
			goto out;
		}
		TAKE(*arr[a], p->n * sizeof(double));
	}
	for (size_t i = 0; i < p->n; i++)
		if (!isfinite(p->x[i]) || !isfinite(p->y[i]) || !isfinite(p->z[i])
		    || !(p->r[i] > 0.0) || !isfinite(p->r[i])) {
			rc = corrupt(err, errlen, path, "a grain's position or radius is not finite");
			goto out;
		}
#undef TAKE
	rc = 0;
out:
	free(buf);
	if (rc < 0)
		dem_packing_free(p);
	return rc;
}

int
dem_cache_path(const char *dir, const char *key, char *out, size_t outlen)
{
	return cache_path(dir, "pack", key, out, outlen);
}

int
dem_cache_load(const char *dir, const char *key, struct dem_packing *p,
	       char *err, size_t errlen)
{
	char path[4096];
	uint64_t meta[3];
	int64_t sweeps;
	int rc;

	memset(p, 0, sizeof(*p));
	if ((rc = dem_cache_path(dir, key, path, sizeof(path))) < 0) {
		snprintf(err, errlen, "dem cache: directory '%s': path too long", dir);
		return rc;
	}
	if ((rc = file_load(path, MAGIC, key, meta, 3, p, err, errlen)) < 0)
		return rc;
	memcpy(&p->phi, &meta[0], 8);
	memcpy(&p->max_overlap, &meta[1], 8);
	memcpy(&sweeps, &meta[2], 8);
	p->sweeps = (long)sweeps;
	return 0;
}

/* mkdir -p */
static int
make_dirs(const char *dir, char *err, size_t errlen)
{
	char tmp[4096];
	size_t n = strlen(dir);

	if (n == 0 || n >= sizeof(tmp)) {
		snprintf(err, errlen, "dem cache: directory '%s': expected a path", dir);
		return FR_EINVAL;
	}
	memcpy(tmp, dir, n + 1);
	for (size_t i = 1; i <= n; i++)
		if (tmp[i] == '/' || tmp[i] == '\0') {
			char c = tmp[i];

			tmp[i] = '\0';
			if (mkdir(tmp, 0777) != 0 && errno != EEXIST) {
				snprintf(err, errlen, "dem cache: cannot create directory %s: %s",
					 tmp, strerror(errno));
				return FR_EIO;
			}
			tmp[i] = c;
		}
	return 0;
}

static int
file_store(const char *dir, const char *path, const char *magic, const char *key,
	   const void *meta, size_t nmeta, const struct dem_packing *p, char *err, size_t errlen)
{
	char tmp[4096 + 16];
	uint64_t kl = strlen(key), n = p->n, sum = FNV0;
	int fd, rc;
	FILE *f;

	if ((rc = make_dirs(dir, err, errlen)) < 0)
		return rc;
	snprintf(tmp, sizeof(tmp), "%s/.pack-XXXXXX", dir);
	if ((fd = mkstemp(tmp)) < 0 || !(f = fdopen(fd, "wb"))) {
		snprintf(err, errlen, "dem cache: cannot create a file in %s: %s", dir,
			 strerror(errno));
		if (fd >= 0) {
			close(fd);
			unlink(tmp);
		}
		return FR_EIO;
	}
	int ok = 1;
#define PUT(src, size) do { \
		ok &= fwrite((src), 1, (size), f) == (size); \
		sum = fnv1a((src), (size), sum); \
	} while (0)
	PUT(magic, 8);
	PUT(&kl, 8);
	PUT(key, (size_t)kl);
	PUT(&n, 8);
	PUT(meta, 8 * nmeta);
	PUT(p->x, p->n * sizeof(double));
	PUT(p->y, p->n * sizeof(double));
	PUT(p->z, p->n * sizeof(double));
	PUT(p->r, p->n * sizeof(double));
#undef PUT
	ok &= fwrite(&sum, 1, 8, f) == 8;
	ok &= fflush(f) == 0;
	ok &= fsync(fileno(f)) == 0;
	ok &= fclose(f) == 0;
	if (!ok || rename(tmp, path) != 0) {
		snprintf(err, errlen, "dem cache: cannot write %s: %s", path, strerror(errno));
		unlink(tmp);
		return FR_EIO;
	}
	return 0;
}

int
dem_cache_store(const char *dir, const char *key, const struct dem_packing *p,
		char *err, size_t errlen)
{
	char path[4096];
	uint64_t meta[3];
	int64_t sweeps = p->sweeps;
	int rc;

	if ((rc = dem_cache_path(dir, key, path, sizeof(path))) < 0) {
		snprintf(err, errlen, "dem cache: directory '%s': path too long", dir);
		return rc;
	}
	memcpy(&meta[0], &p->phi, 8);
	memcpy(&meta[1], &p->max_overlap, 8);
	memcpy(&meta[2], &sweeps, 8);
	return file_store(dir, path, MAGIC, key, meta, 3, p, err, errlen);
}

/* The closed pack's fields after n: the slabs' offsets, the closing's
 * steps, the generated pack's sweeps and largest overlap. */
#define CLOSED_META 5

int
dem_cache_closed_path(const char *dir, const char *key, char *out, size_t outlen)
{
	return cache_path(dir, "closed", key, out, outlen);
}

int
dem_cache_closed_load(const char *dir, const char *key, struct dem_closed *c,
		      char *err, size_t errlen)
{
	char path[4096];
	uint64_t meta[CLOSED_META];
	int64_t k;
	int rc;

	memset(c, 0, sizeof(*c));
	if ((rc = dem_cache_closed_path(dir, key, path, sizeof(path))) < 0) {
		snprintf(err, errlen, "dem cache: directory '%s': path too long", dir);
		return rc;
	}
	if ((rc = file_load(path, MAGIC_CLOSED, key, meta, CLOSED_META, &c->pk, err, errlen)) < 0)
		return rc;
	memcpy(&c->off[0], &meta[0], 8);
	memcpy(&c->off[1], &meta[1], 8);
	memcpy(&k, &meta[2], 8);
	c->close_steps = (long)k;
	memcpy(&k, &meta[3], 8);
	c->pk.sweeps = (long)k;
	memcpy(&c->pk.max_overlap, &meta[4], 8);
	if (!isfinite(c->off[0]) || !isfinite(c->off[1]) || c->close_steps < 0) {
		dem_packing_free(&c->pk);
		return corrupt(err, errlen, path, "a slab's offset is not finite");
	}
	return 0;
}

int
dem_cache_closed_store(const char *dir, const char *key, const struct dem_closed *c,
		       char *err, size_t errlen)
{
	char path[4096];
	uint64_t meta[CLOSED_META];
	int64_t k;
	int rc;

	if ((rc = dem_cache_closed_path(dir, key, path, sizeof(path))) < 0) {
		snprintf(err, errlen, "dem cache: directory '%s': path too long", dir);
		return rc;
	}
	memcpy(&meta[0], &c->off[0], 8);
	memcpy(&meta[1], &c->off[1], 8);
	k = c->close_steps;
	memcpy(&meta[2], &k, 8);
	k = c->pk.sweeps;
	memcpy(&meta[3], &k, 8);
	memcpy(&meta[4], &c->pk.max_overlap, 8);
	return file_store(dir, path, MAGIC_CLOSED, key, meta, CLOSED_META, &c->pk, err, errlen);
}

int
dem_cache_dir(const char *dir, char *out, size_t outlen)
{
	int k;

	if (dir && dir[0] == '\0') {
		out[0] = '\0';
		return 0;
	}
	if (!dir) {
		if (dem_cache_default_dir(out, outlen) < 0)
			out[0] = '\0';   /* nowhere to keep it */
		return 0;
	}
	k = snprintf(out, outlen, "%s", dir);
	return k < 0 || (size_t)k >= outlen ? FR_ERANGE : 0;
}

int
dem_cache_packing(const char *dir, const struct dem_packing_spec *s,
		  struct dem_packing *p, int *hit, char *err, size_t errlen)
{
	char key[8192], def[4096];
	int rc;

	*hit = 0;
	if (dir && dir[0] == '\0')
		return dem_packing_make(s, p, err, errlen);
	if (!dir) {
		if (dem_cache_default_dir(def, sizeof(def)) < 0)
			return dem_packing_make(s, p, err, errlen);   /* nowhere to keep it */
		dir = def;
	}
	if ((rc = dem_cache_key(s, key, sizeof(key))) < 0) {
		snprintf(err, errlen, "dem cache: the pack's key is too long (PSD of %d points)",
			 s->sizes.psd_n);
		return rc;
	}
	rc = dem_cache_load(dir, key, p, err, errlen);
	if (rc == 0) {
		*hit = 1;
		return 0;
	}
	if (rc != FR_ENOTFOUND)
		return rc;
	if ((rc = dem_packing_make(s, p, err, errlen)) < 0)
		return rc;
	if ((rc = dem_cache_store(dir, key, p, err, errlen)) < 0) {
		dem_packing_free(p);
		return rc;
	}
	return 0;
}
