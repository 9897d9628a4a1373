/* Output folders: the lock, the manifest, sets of files committed together, run folders.
 * Invariants: one process at a time writes a folder (flock on DIR/.ihsim.lock, held for the whole
 * write); DIR/MANIFEST is removed before a set's renames and written after them, so a complete
 * MANIFEST whose files all have their listed sizes means a complete set; the commit marker of a
 * run folder (DIR/.commit) holds only "PID main" or "PID beside", and recovery renames only
 * DIR/.trace.csv.tmp.PID and DIR/.summary.json.tmp.PID to names fixed here: no path is ever read
 * from a file. The lock is opened with O_NOFOLLOW and used only when it is a regular file with one
 * link; it is truncated only once held. Stale files of a set are found by listing the folder and
 * matching names only: no user path is ever a glob pattern. */
#include "io/output.h"
#include "core/xxh64.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/core.h"
#include "core/text.h"

#define LOCK_NAME ".ihsim.lock"
#define MANIFEST_NAME "MANIFEST"
#define MANIFEST_HEAD "ihsim manifest 2\n" /* 2: XXH64 content hashes (1: FNV-1a, read as unlisted) */

/* ---------------------------------------------------------------- the lock */

static void holder_pid(int fd, char *pid, size_t len) {
    ssize_t n = pread(fd, pid, len - 1, 0);
    pid[n > 0 ? n : 0] = '\0';
    pid[strspn(pid, "0123456789")] = '\0';
    if (!pid[0]) snprintf(pid, len, "?");
}

int io_dir_lock(const char *dir) { return io_dir_lock_named(dir, LOCK_NAME); }

/* The lock file opened without following a symlink, and refused unless it is a regular file with
 * one name (a symlink or a hard link planted there would have its target overwritten with the PID). */
static int lock_open(const char *path) {
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
    if (fd < 0) {
        ih_set_error(errno == ELOOP ? "%s: the folder's lock is a symbolic link: refusing to follow it (remove it, or give another output)"
                                    : "%s: cannot create the folder's lock: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
        ih_set_error("%s: the folder's lock is not a regular file of its own: refusing to use it (remove it, or give another output)", path);
        close(fd);
        errno = EPERM;
        return -1;
    }
    return fd;
}

int io_dir_lock_named(const char *dir, const char *name) {
    char path[IO_PATH];
    if (io_path(path, sizeof path, dir, name) != 0 || io_mkdirs(dir) != 0) return -1;
    int fd = lock_open(path);
    if (fd < 0) return -1;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        char pid[32];
        holder_pid(fd, pid, sizeof pid);
        close(fd);
        if (e == EWOULDBLOCK)
            ih_set_error("%s: in use by another ihsim (pid %s holds %s): wait for it to end, or give another output folder",
                         dir, pid, path);
        else ih_set_error("%s: cannot lock: %s", path, strerror(e));
        return -1;
    }
    char pid[32]; /* truncated and written only now that the lock is held */
    int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)n, 0) != n) { /* the pid only names the holder in a message */ }
    return fd;
}

void io_dir_unlock(int fd) {
    if (fd >= 0) close(fd); /* closing the last descriptor of the open file releases the flock */
}

/* ---------------------------------------------------------------- the manifest */

/* A file's XXH64 (seed 0) and size (-1 when unreadable). */
static unsigned long long hash_file(const char *path, long long *size) {
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    core_xxh64 x;
    core_xxh64_init(&x, 0);
    char buf[65536];
    size_t n;
    *size = 0;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) { core_xxh64_add(&x, buf, n); *size += (long long)n; }
    fclose(f);
    return core_xxh64_end(&x);
}

/* MANIFEST for names, hashed from the files at src[i] (their temporaries, before the renames; NULL:
 * dir/names[i]), written and closed under its temporary name: the caller renames it in
 * (io_rename_in) once the files are in place, which needs no space. 0 or -1 with ih_last_error. */
static int manifest_prepare(io_file *o, const char *dir, const char *const *names, const char *const *src, int n,
                            const io_hooks *hooks) {
    if (io_open(o, dir, MANIFEST_NAME, hooks) != 0) return -1;
    fputs(MANIFEST_HEAD, o->f);
    for (int i = 0; i < n; i++) {
        char p[IO_PATH];
        long long size = -1;
        if (io_path(p, sizeof p, dir, names[i]) != 0) { io_abort(o); return -1; }
        unsigned long long h = hash_file(src && src[i] ? src[i] : p, &size);
        if (size < 0) { ih_set_error("%s: cannot read back for the manifest: %s", p, strerror(errno)); io_abort(o); return -1; }
        fprintf(o->f, "%lld %016llx %s\n", size, h, names[i]);
    }
    fputs("end\n", o->f);
    return io_finish(o);
}

int io_manifest_write(const char *dir, const char *const *names, int n) {
    io_file o;
    return manifest_prepare(&o, dir, names, NULL, n, NULL) != 0 ? -1 : io_rename_in(&o);
}

/* One manifest line "SIZE HASH NAME" checked against the folder: 1 if the file has that size. */
static int manifest_line_ok(const char *dir, const char *line, const char *want, int *found) {
    long long size;
    char hash[17];
    int off = 0;
    if (sscanf(line, "%lld %16[0-9a-f] %n", &size, hash, &off) != 2 || off == 0) return 0;
    char name[IO_PATH], p[IO_PATH];
    snprintf(name, sizeof name, "%s", line + off);
    name[strcspn(name, "\n")] = '\0';
    if (!name[0] || strstr(name, "..") || name[0] == '/') return 0;
    if (want && !strcmp(name, want)) *found = 1;
    struct stat st;
    return io_path(p, sizeof p, dir, name) == 0 && stat(p, &st) == 0 && S_ISREG(st.st_mode) && st.st_size == size;
}

int io_manifest_older(const char *dir) {
    char p[IO_PATH], line[64];
    if (io_path(p, sizeof p, dir, MANIFEST_NAME) != 0) return 0;
    FILE *f = fopen(p, "r");
    if (!f) return 0;
    int old = fgets(line, sizeof line, f) && !strcmp(line, "ihsim manifest 1\n");
    fclose(f);
    return old;
}

int io_manifest_ok(const char *dir, const char *name) {
    char p[IO_PATH], line[IO_PATH + 64];
    if (io_path(p, sizeof p, dir, MANIFEST_NAME) != 0) return 0;
    FILE *f = fopen(p, "r");
    if (!f) return 0;
    int ok = fgets(line, sizeof line, f) && !strcmp(line, MANIFEST_HEAD), ended = 0, found = name == NULL;
    while (ok && fgets(line, sizeof line, f)) {
        if (!strcmp(line, "end\n")) { ended = 1; break; }
        ok = manifest_line_ok(dir, line, name, &found);
    }
    fclose(f);
    return ok && ended && found;
}

int io_manifest_verify(const char *dir, const char *name, char *why, size_t len) {
    char p[IO_PATH], line[IO_PATH + 64];
    if (why && len) why[0] = '\0';
    if (io_path(p, sizeof p, dir, MANIFEST_NAME) != 0) return IO_MF_UNLISTED;
    FILE *f = fopen(p, "r");
    if (!f) return IO_MF_UNLISTED;
    int ok = fgets(line, sizeof line, f) && !strcmp(line, MANIFEST_HEAD), ended = 0, found = 0;
    long long want_size = -1;
    char want_hash[17] = "";
    while (ok && fgets(line, sizeof line, f)) {
        if (!strcmp(line, "end\n")) { ended = 1; break; }
        long long size;
        char hash[17];
        int off = 0;
        if (sscanf(line, "%lld %16[0-9a-f] %n", &size, hash, &off) != 2 || off == 0) { ok = 0; break; }
        line[strcspn(line, "\n")] = '\0';
        if (!strcmp(line + off, name)) { found = 1; want_size = size; snprintf(want_hash, sizeof want_hash, "%s", hash); }
    }
    fclose(f);
    if (!ok || !ended || !found) return IO_MF_UNLISTED;
    long long size = -1;
    if (io_path(p, sizeof p, dir, name) != 0) return IO_MF_BAD;
    unsigned long long h = hash_file(p, &size);
    char hs[17];
    snprintf(hs, sizeof hs, "%016llx", h);
    if (size < 0) { if (why) snprintf(why, len, "unreadable, MANIFEST lists %lld bytes", want_size); return IO_MF_BAD; }
    if (size != want_size) { if (why) snprintf(why, len, "%lld bytes, MANIFEST lists %lld", size, want_size); return IO_MF_BAD; }
    if (strcmp(hs, want_hash) != 0) { if (why) snprintf(why, len, "hash %s, MANIFEST lists %s", hs, want_hash); return IO_MF_BAD; }
    return IO_MF_OK;
}

static void manifest_remove(const char *dir) {
    char p[IO_PATH];
    if (io_path(p, sizeof p, dir, MANIFEST_NAME) == 0) unlink(p);
}

/* ---------------------------------------------------------------- sets */

void io_set_init(io_set *s, const char *dir, const io_hooks *hooks) {
    memset(s, 0, sizeof *s);
    s->hooks = hooks;
    snprintf(s->dir, sizeof s->dir, "%s", dir); /* io_open refuses a dir that does not fit */
}

FILE *io_set_open(io_set *s, const char *name) {
    if (s->n == IO_SET_MAX) { ih_set_error("%s: more than %d files in one output set", s->dir, IO_SET_MAX); return NULL; }
    io_file *f = realloc(s->f, sizeof *f * (size_t)(s->n + 1));
    char **nm = f ? realloc(s->name, sizeof *nm * (size_t)(s->n + 1)) : NULL;
    if (f) s->f = f;
    if (nm) s->name = nm;
    if (!f || !nm || !(s->name[s->n] = strdup(name))) { ih_set_error("%s: out of memory", s->dir); return NULL; }
    if (io_open(&s->f[s->n], s->dir, name, s->hooks) != 0) { free(s->name[s->n]); return NULL; }
    return s->f[s->n++].f;
}

static void set_free(io_set *s) {
    for (int i = 0; i < s->n; i++) free(s->name[i]);
    free(s->f);
    free(s->name);
    s->f = NULL;
    s->name = NULL;
    s->n = 0;
}

void io_set_abort(io_set *s) {
    for (int i = 0; i < s->n; i++) io_abort(&s->f[i]);
    set_free(s);
}

/* 1 if the set holds path. */
static int set_holds(const io_set *s, const char *path) {
    for (int k = 0; k < s->n; k++)
        if (!strcmp(s->f[k].path, path)) return 1;
    return 0;
}

/* Remove the regular files of dir/SUB whose names match NAME (pattern "SUB/NAME", SUB a plain
 * folder name, NAME an fnmatch pattern) that the set does not hold. The folder is listed, never
 * globbed: the user's folder name may hold glob characters of its own. */
static void remove_stale(const io_set *s, const char *pattern) {
    char sub[IO_PATH], p[IO_PATH];
    if (!pattern) return;
    const char *slash = strrchr(pattern, '/'), *name = slash ? slash + 1 : pattern;
    int n = slash ? snprintf(sub, sizeof sub, "%s/%.*s", s->dir, (int)(slash - pattern), pattern) : snprintf(sub, sizeof sub, "%s", s->dir);
    if (n < 0 || (size_t)n >= sizeof sub) return;
    DIR *d = opendir(sub);
    struct dirent *e;
    struct stat st;
    while (d && (e = readdir(d)))
        if (fnmatch(name, e->d_name, FNM_PERIOD) == 0 && io_path(p, sizeof p, sub, e->d_name) == 0 && !set_holds(s, p) &&
            lstat(p, &st) == 0 && S_ISREG(st.st_mode))
            remove(p);
    if (d) closedir(d);
}

int io_set_commit(io_set *s, const char *stale) {
    for (int i = 0; i < s->n; i++)
        if (io_finish(&s->f[i]) != 0) {
            io_set_abort(s); /* every temporary removed: the folder keeps its previous set */
            return -1;
        }
    const char **src = malloc(sizeof *src * (size_t)(s->n ? s->n : 1));
    io_file man;
    if (!src) { ih_set_error("%s: out of memory", s->dir); io_set_abort(s); return -1; }
    for (int i = 0; i < s->n; i++) src[i] = s->f[i].tmp;
    int rc = manifest_prepare(&man, s->dir, (const char *const *)s->name, src, s->n, s->hooks); /* all space is taken before the renames */
    free(src);
    if (rc != 0) { io_set_abort(s); return -1; }
    manifest_remove(s->dir); /* from here until MANIFEST is renamed in the folder holds no complete set */
    for (int i = 0; i < s->n; i++)
        if (rc == 0) rc = io_rename_in(&s->f[i]);
        else io_abort(&s->f[i]);
    if (rc == 0) remove_stale(s, stale);
    if (rc == 0) rc = io_rename_in(&man);
    else io_abort(&man);
    set_free(s);
    return rc;
}

/* ---------------------------------------------------------------- temporaries */

static int pid_alive(long pid) { return pid > 0 && (kill((pid_t)pid, 0) == 0 || errno != ESRCH); }

/* The pid of a temporary's name .NAME.tmp.PID, or -1 if the name is not one. */
static long temp_pid(const char *name) {
    const char *t = strstr(name, ".tmp.");
    if (name[0] != '.' || !t) return -1;
    while (strstr(t + 1, ".tmp.")) t = strstr(t + 1, ".tmp.");
    char *end;
    long pid = strtol(t + 5, &end, 10);
    return *end == '\0' && end != t + 5 && pid > 0 ? pid : -1;
}

void io_remove_stale_temps(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char path[IO_PATH];
    while ((e = readdir(d))) {
        long pid = temp_pid(e->d_name);
        if (pid < 0 || pid == (long)getpid() || pid_alive(pid)) continue;
        if (io_path(path, sizeof path, dir, e->d_name) == 0) remove(path);
    }
    closedir(d);
}

/* ---------------------------------------------------------------- run folders
 * A run's trace.csv and summary.json are replaced together or not at all: both are written under
 * temporary names (.trace.csv.tmp.PID, .summary.json.tmp.PID), synced when the writer asks (ih_run_options.fsync); then
 * the marker .commit ("PID main", or "PID beside" for a failed rerun beside a complete run) is
 * written (under a temporary name, renamed: atomic); then MANIFEST is removed, the two renamed,
 * MANIFEST written and the marker removed. Whoever next takes the folder's lock completes a
 * marked commit (roll forward) and removes temporaries of processes that are gone (roll back). */

static const char *const run_final[2][2] = { { "trace.csv", "summary.json" }, { "failed_trace.csv", "failed_summary.json" } };

static int write_marker(const char *dir, long pid, int beside, const io_hooks *hooks) {
    io_file o;
    if (io_open(&o, dir, ".commit", hooks) != 0) return -1;
    fprintf(o.f, "%ld %s\n", pid, beside ? "beside" : "main");
    return io_commit(&o);
}

/* The marker's pid and mode (1 beside, 0 main), or -1 when there is none or it is not one. */
static int read_marker(const char *dir, long *pid) {
    char p[IO_PATH], buf[64];
    if (io_path(p, sizeof p, dir, ".commit") != 0) return -1;
    FILE *f = fopen(p, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    char *end;
    *pid = strtol(buf, &end, 10);
    if (end == buf || buf[0] < '0' || buf[0] > '9' || *pid <= 0 || *end != ' ') return -1;
    return !strcmp(end + 1, "beside\n") ? 1 : !strcmp(end + 1, "main\n") ? 0 : -1;
}

static void remove_in(const char *dir, const char *name) {
    char p[IO_PATH];
    if (io_path(p, sizeof p, dir, name) == 0) remove(p);
}

/* The marked process's two temporaries and their final names. 0 or -1 with ih_last_error. */
static int marked_names(const char *dir, long pid, int beside, char tmp[2][IO_PATH], char dst[2][IO_PATH]) {
    for (int k = 0; k < 2; k++) {
        char tname[64];
        snprintf(tname, sizeof tname, ".%s.tmp.%ld", run_final[0][k], pid);
        if (io_path(tmp[k], IO_PATH, dir, tname) != 0 || io_path(dst[k], IO_PATH, dir, run_final[beside][k]) != 0) return -1;
    }
    return 0;
}

/* The pair's MANIFEST, hashed from the temporaries still there (the final files otherwise),
 * prepared before the renames so that its space is taken first; the old one removed. */
static int prepare_pair_manifest(io_file *man, const char *dir, char tmp[2][IO_PATH], const io_hooks *hooks) {
    const char *src[2] = { access(tmp[0], F_OK) == 0 ? tmp[0] : NULL, access(tmp[1], F_OK) == 0 ? tmp[1] : NULL };
    if (manifest_prepare(man, dir, run_final[0], src, 2, hooks) != 0) return -1;
    manifest_remove(dir);
    return 0;
}

static int rename_marked(char tmp[2][IO_PATH], char dst[2][IO_PATH]) {
    for (int k = 0; k < 2; k++)
        if (access(tmp[k], F_OK) == 0 && rename(tmp[k], dst[k]) != 0) {
            ih_set_error("%s: cannot rename to %s: %s", tmp[k], dst[k], strerror(errno));
            return -1;
        }
    return 0;
}

/* Complete the marked commit: rename the marked process's two temporaries (those that still
 * exist); for a main commit MANIFEST goes in last and an earlier failure's files go; the marker
 * is removed in any case (one that is not a marker unread). 0, or -1 with ih_last_error. */
static int roll_forward(const char *dir, const io_hooks *hooks) {
    long pid;
    int beside = read_marker(dir, &pid), rc = 0;
    char tmp[2][IO_PATH], dst[2][IO_PATH];
    io_file man = { .f = NULL, .buf = NULL, .lock = -1 };
    man.tmp[0] = '\0';
    if (beside >= 0) rc = marked_names(dir, pid, beside, tmp, dst);
    if (beside == 0 && rc == 0) rc = prepare_pair_manifest(&man, dir, tmp, hooks);
    if (beside >= 0 && rc == 0) rc = rename_marked(tmp, dst);
    if (beside == 0 && rc == 0) {
        rc = io_rename_in(&man);
        remove_in(dir, run_final[1][0]);
        remove_in(dir, run_final[1][1]);
    } else io_abort(&man);
    remove_in(dir, ".commit");
    return rc;
}

int io_run_recover(const char *dir) {
    struct stat st;
    if (stat(dir, &st) != 0) return errno == ENOENT ? 0 : -1;
    int fd = io_dir_lock(dir);
    if (fd < 0) return 0; /* a writer holds it: nothing is left over */
    roll_forward(dir, NULL);
    io_remove_stale_temps(dir);
    io_dir_unlock(fd);
    return 0;
}

int io_run_open(io_run_files *r, const char *dir, const io_hooks *hooks) {
    memset(r, 0, sizeof *r);
    r->hooks = hooks;
    r->lock = -1;
    if ((size_t)snprintf(r->dir, sizeof r->dir, "%s", dir) >= sizeof r->dir)
        return io_path(r->dir, sizeof r->dir, dir, "trace.csv"); /* the message of a path too long */
    if ((r->lock = io_dir_lock(dir)) < 0) return -1;
    roll_forward(dir, hooks);
    io_remove_stale_temps(dir);
    if (io_open(&r->trace, dir, "trace.csv", hooks) != 0) { io_run_abort(r); return -1; }
    io_unbuffered(&r->trace); /* the run hands it 64 kB blocks of rows (run_flush_trace) */
    if (io_open(&r->summary, dir, "summary.json", hooks) != 0) { io_run_abort(r); return -1; }
    return 0;
}

/* 1 if dir's summary.json says status "ok" (a complete earlier run). */
static int has_good_pair(const char *dir) {
    char p[IO_PATH], buf[256];
    if (!io_manifest_ok(dir, "summary.json") || io_path(p, sizeof p, dir, "summary.json") != 0) return 0;
    FILE *f = fopen(p, "r");
    if (!f) return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, "\"status\": \"ok\"") != NULL;
}

int io_run_commit(io_run_files *r, int failed) {
    io_file *fs[2] = { &r->trace, &r->summary };
    int bad = 0;
    for (int k = 0; k < 2 && !bad; k++) bad = io_finish(fs[k]) != 0;
    if (bad) { io_run_abort(r); return -1; }
    /* a failed rerun keeps the earlier complete pair and writes beside it under names that say so */
    int beside = failed && has_good_pair(r->dir);
    if (write_marker(r->dir, (long)getpid(), beside, r->hooks) != 0) {
        io_run_abort(r);
        return -1;
    }
    int rc = roll_forward(r->dir, r->hooks);
    for (int k = 0; k < 2; k++) io_abort(fs[k]); /* renamed (or, after a failure, removed): forgotten */
    r->beside = beside;
    io_dir_unlock(r->lock);
    r->lock = -1;
    return rc;
}

void io_run_abort(io_run_files *r) {
    if (r->trace.f || r->trace.tmp[0]) io_abort(&r->trace);
    if (r->summary.f || r->summary.tmp[0]) io_abort(&r->summary);
    io_dir_unlock(r->lock);
    r->lock = -1;
}
