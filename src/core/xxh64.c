/* XXH64 (see xxh64.h), written from the specification's description: four lanes over 32-byte
 * stripes, then the tail in 8-, 4- and 1-byte steps and the final avalanche. Invariants: the
 * result depends only on the bytes and the seed, not on how they were split (a partial stripe
 * waits in buf); values read little-endian, as the specification defines them. */
#include "core/xxh64.h"

#include <string.h>

#define P1 0x9E3779B185EBCA87ULL
#define P2 0xC2B2AE3D27D4EB4FULL
#define P3 0x165667B19E3779F9ULL
#define P4 0x85EBCA77C2B2AE63ULL
#define P5 0x27D4EB2F165667C5ULL

static uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

static uint64_t read64(const unsigned char *p) {
    uint64_t v;
    memcpy(&v, p, sizeof v); /* one load */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    v = __builtin_bswap64(v);
#endif
    return v;
}

static uint64_t read32(const unsigned char *p) { return (uint64_t)p[0] | (uint64_t)p[1] << 8 | (uint64_t)p[2] << 16 | (uint64_t)p[3] << 24; }

/* The specification's round: one 8-byte lane input into an accumulator. */
static uint64_t round64(uint64_t acc, uint64_t in) { return rotl(acc + in * P2, 31) * P1; }

static uint64_t merge(uint64_t h, uint64_t v) { return (h ^ round64(0, v)) * P1 + P4; }

static void stripe(core_xxh64 *x, const unsigned char *p) {
    for (int i = 0; i < 4; i++) x->v[i] = round64(x->v[i], read64(p + 8 * i));
}

void core_xxh64_init(core_xxh64 *x, uint64_t seed) {
    memset(x, 0, sizeof *x);
    x->seed = seed;
    x->v[0] = seed + P1 + P2;
    x->v[1] = seed + P2;
    x->v[2] = seed;
    x->v[3] = seed - P1;
}

void core_xxh64_add(core_xxh64 *x, const void *data, size_t n) {
    const unsigned char *p = data;
    x->total += n;
    if (x->nbuf) { /* complete the waiting stripe first */
        size_t k = 32 - x->nbuf < n ? 32 - x->nbuf : n;
        memcpy(x->buf + x->nbuf, p, k);
        x->nbuf += k, p += k, n -= k;
        if (x->nbuf < 32) return;
        stripe(x, x->buf);
        x->nbuf = 0;
    }
    if (n >= 32) { /* the lanes in locals: stores through x could alias the bytes read */
        uint64_t v0 = x->v[0], v1 = x->v[1], v2 = x->v[2], v3 = x->v[3];
        for (; n >= 32; p += 32, n -= 32) {
            v0 = round64(v0, read64(p));
            v1 = round64(v1, read64(p + 8));
            v2 = round64(v2, read64(p + 16));
            v3 = round64(v3, read64(p + 24));
        }
        x->v[0] = v0, x->v[1] = v1, x->v[2] = v2, x->v[3] = v3;
    }
    memcpy(x->buf, p, n);
    x->nbuf = n;
}

uint64_t core_xxh64_end(const core_xxh64 *x) {
    uint64_t h;
    if (x->total >= 32) {
        h = rotl(x->v[0], 1) + rotl(x->v[1], 7) + rotl(x->v[2], 12) + rotl(x->v[3], 18);
        for (int i = 0; i < 4; i++) h = merge(h, x->v[i]);
    } else h = x->seed + P5;
    h += x->total;
    const unsigned char *p = x->buf;
    size_t n = x->nbuf;
    for (; n >= 8; p += 8, n -= 8) h = rotl(h ^ round64(0, read64(p)), 27) * P1 + P4;
    if (n >= 4) { h = rotl(h ^ read32(p) * P1, 23) * P2 + P3; p += 4, n -= 4; }
    for (; n > 0; p++, n--) h = rotl(h ^ *p * P5, 11) * P1;
    h ^= h >> 33;
    h *= P2;
    h ^= h >> 29;
    h *= P3;
    return h ^ (h >> 32);
}
