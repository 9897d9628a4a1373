/* The fishhook's SIS pre-run results, kept per process: a sweep over speeds, a critical-speed
 * bisection or a Python loop runs the same 27.7 s SIS of the same vehicle once instead of at every
 * speed (the SIS runs at its own speed, sis_speed_mps, whatever the fishhook's).
 * Invariants: an entry is found only for exactly the same SIS: the key is the INI text of the SIS
 * scenario, vehicle and suspension (io/model_text.c: every field, doubles to 17 digits) plus the
 * content hashes of the files they name (tyres, road profile), so any change of anything the SIS
 * depends on, an edited file included, misses; a found value is the one the same run computed, so
 * the outputs are the same bytes with or without the cache. Guarded by a mutex for runs in threads.
 * Only successful pre-runs are kept (a failure is computed again, and says so again). A result can
 * also be handed in (ih_model_sis_put, run.c: keyed here by the model's own inputs, so it serves
 * only models with the same SIS; a study's parent computes one in a worker and hands it to the
 * workers of the runs that need it). */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "core/text.h"
#include "io/model_files.h"
#include "run/run_internal.h"

#define SIS_CACHE 8
static struct { char *key; double delta_deg; } sis_cache[SIS_CACHE];
static int sis_next;
static long sis_hits; /* for the tests: pre-runs taken from the cache */
static long sis_runs; /* for the tests: pre-runs integrated */
static pthread_mutex_t sis_lock = PTHREAD_MUTEX_INITIALIZER;

/* "texts + file hashes" of an SIS model, malloc'd, or NULL: not cached (a field no INI text can
 * carry; the run itself then says what is wrong with it). */
char *run_sis_key(const def_scenario *c, const def_vehicle *v, const def_suspension *s) {
    char *t[3] = { NULL, NULL, NULL };
    char *key = NULL;
    if (ih_scenario_text_of(c, &t[0]) == IH_OK && ih_vehicle_text_of(v, &t[1]) == IH_OK && ih_suspension_text_of(s, &t[2]) == IH_OK) {
        unsigned long long h = CORE_FNV_START;
        for (int a = 0; a < v->naxle; a++) h = core_fnv_file(h, v->axle[a].tyre_file);
        h = core_fnv_file(h, c->road.csv_path);
        size_t n = strlen(t[0]) + strlen(t[1]) + strlen(t[2]) + 32;
        key = malloc(n);
        if (key) snprintf(key, n, "%s%s%s%016llx", t[0], t[1], t[2], h);
    }
    for (int i = 0; i < 3; i++) free(t[i]);
    return key;
}

int run_sis_cache_get(const char *key, double *delta_deg) {
    int hit = 0;
    pthread_mutex_lock(&sis_lock);
    for (int i = 0; key && i < SIS_CACHE && !hit; i++)
        if (sis_cache[i].key && !strcmp(sis_cache[i].key, key)) *delta_deg = sis_cache[i].delta_deg, hit = 1;
    sis_hits += hit;
    pthread_mutex_unlock(&sis_lock);
    return hit;
}

void run_sis_cache_put(const char *key, double delta_deg) {
    char *k = key ? strdup(key) : NULL;
    if (!k) return;
    pthread_mutex_lock(&sis_lock);
    int i = 0;
    while (i < SIS_CACHE && !(sis_cache[i].key && !strcmp(sis_cache[i].key, k))) i++;
    if (i == SIS_CACHE) { /* a new key: the oldest entry's place */
        i = sis_next;
        sis_next = (sis_next + 1) % SIS_CACHE;
    }
    free(sis_cache[i].key); /* one entry a key: a value handed in replaces the earlier one */
    sis_cache[i].key = k;
    sis_cache[i].delta_deg = delta_deg;
    pthread_mutex_unlock(&sis_lock);
}

long run_sis_cache_hits(void) {
    pthread_mutex_lock(&sis_lock);
    long n = sis_hits;
    pthread_mutex_unlock(&sis_lock);
    return n;
}

void run_sis_count_run(void) {
    pthread_mutex_lock(&sis_lock);
    sis_runs++;
    pthread_mutex_unlock(&sis_lock);
}

long run_sis_cache_runs(void) {
    pthread_mutex_lock(&sis_lock);
    long n = sis_runs;
    pthread_mutex_unlock(&sis_lock);
    return n;
}
