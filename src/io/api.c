/* The public ihsim_io.h over the library's own writers and readers (output.c, outdir.c,
 * core/text.c, core/csv.c, core/core.c): handles allocated here, sizes of the caller's structs
 * checked, errors as ih_status with the message in ih_last_error. Nothing of its own is kept. */
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "core/csv.h"
#include "core/text.h"
#include "io/output.h"
#include "ihsim/ihsim_io.h"

struct ih_file { io_file f; };
struct ih_file_set { io_set s; };

/* hooks NULL, or of this library's size. */
static ih_status hooks_ok(const char *fn, const ih_io_hooks *hooks) {
    return hooks ? ih_check_size(fn, "hooks->size", hooks->size, sizeof *hooks) : IH_OK;
}

/* A file name inside its folder (dir given): not empty, not absolute, no ".." component; a path
 * (dir NULL): not empty and not ending in '/' (a folder). IH_OK or IH_ERR_INPUT. */
static ih_status name_ok(const char *fn, const char *dir, const char *name) {
    size_t n = strlen(name);
    int bad = n == 0 || name[n - 1] == '/';
    for (const char *p = name; dir && !bad && *p; p += strcspn(p, "/"), p += *p == '/')
        bad = (p == name && *p == '/') || (!strncmp(p, "..", 2) && (p[2] == '/' || p[2] == '\0'));
    if (bad) ih_set_error("%s: '%.80s' (valid: %s)", fn, name, dir ? "a file name inside the folder: not empty, not absolute, no '..'" : "a file's path, not a folder's");
    return bad ? IH_ERR_INPUT : IH_OK;
}

static ih_status file_open(const char *fn, const char *dir, const char *name, const ih_io_hooks *hooks, ih_file **out) {
    if (!out) { ih_set_error("%s: out is NULL", fn); return IH_ERR_INPUT; }
    *out = NULL;
    if (!name) { ih_set_error("%s: %s is NULL", fn, dir ? "name" : "path"); return IH_ERR_INPUT; }
    if (name_ok(fn, dir, name) != IH_OK) return IH_ERR_INPUT;
    if (hooks_ok(fn, hooks) != IH_OK) return IH_ERR_INPUT;
    ih_file *f = calloc(1, sizeof *f);
    if (!f) { ih_set_error("%s: out of memory", fn); return IH_ERR_IO; }
    if ((dir ? io_open(&f->f, dir, name, hooks) : io_open_path(&f->f, name, hooks)) != 0) { free(f); return IH_ERR_IO; }
    *out = f;
    return IH_OK;
}

ih_status ih_file_open(const char *dir, const char *name, const ih_io_hooks *hooks, ih_file **out) {
    if (!dir) { ih_set_error("ih_file_open: dir is NULL"); if (out) *out = NULL; return IH_ERR_INPUT; }
    return file_open("ih_file_open", dir, name, hooks, out);
}

ih_status ih_file_open_path(const char *path, const ih_io_hooks *hooks, ih_file **out) {
    return file_open("ih_file_open_path", NULL, path, hooks, out);
}

FILE *ih_file_stream(const ih_file *f) { return f ? f->f.f : NULL; }

ih_status ih_file_commit(ih_file *f) {
    if (!f) { ih_set_error("ih_file_commit: f is NULL"); return IH_ERR_INPUT; }
    int rc = io_commit(&f->f);
    free(f);
    return rc == 0 ? IH_OK : IH_ERR_IO;
}

void ih_file_abort(ih_file *f) {
    if (!f) return;
    io_abort(&f->f);
    free(f);
}

ih_status ih_mkdirs(const char *dir) {
    if (!dir) { ih_set_error("ih_mkdirs: dir is NULL"); return IH_ERR_INPUT; }
    if (!dir[0]) { ih_set_error("ih_mkdirs: an empty folder name (valid: a path)"); return IH_ERR_INPUT; }
    return io_mkdirs(dir) == 0 ? IH_OK : IH_ERR_IO;
}

ih_status ih_path_join(char *out, size_t len, const char *dir, const char *name) {
    if (!out || !len || !dir || !name) { ih_set_error("ih_path_join: a NULL argument or len 0"); return IH_ERR_INPUT; }
    return io_path(out, len, dir, name) == 0 ? IH_OK : IH_ERR_INPUT;
}

int ih_dir_lock(const char *dir) {
    if (!dir) { ih_set_error("ih_dir_lock: dir is NULL"); return -1; }
    return io_dir_lock(dir);
}

int ih_dir_lock_named(const char *dir, const char *name) {
    if (!dir || !name) { ih_set_error("ih_dir_lock_named: dir or name is NULL"); return -1; }
    if (!name[0] || strchr(name, '/') || !strcmp(name, "..") || !strcmp(name, ".")) {
        ih_set_error("ih_dir_lock_named: name '%.80s' (valid: a file name in the folder, without '/')", name);
        return -1;
    }
    return io_dir_lock_named(dir, name);
}

void ih_dir_unlock(int fd) { if (fd >= 0) io_dir_unlock(fd); }
int ih_manifest_ok(const char *dir, const char *name) { return dir ? io_manifest_ok(dir, name) : 0; }
int ih_manifest_older(const char *dir) { return dir ? io_manifest_older(dir) : 0; }

int ih_manifest_verify(const char *dir, const char *name, char *why, size_t len) {
    if (dir && name) return io_manifest_verify(dir, name, why, len); /* why may be NULL there */
    if (why && len) why[0] = '\0';
    return IH_MANIFEST_UNLISTED;
}

ih_status ih_file_set_new(const char *dir, const ih_io_hooks *hooks, ih_file_set **out) {
    if (!out) { ih_set_error("ih_file_set_new: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!dir) { ih_set_error("ih_file_set_new: dir is NULL"); return IH_ERR_INPUT; }
    if (hooks_ok("ih_file_set_new", hooks) != IH_OK) return IH_ERR_INPUT;
    ih_file_set *s = malloc(sizeof *s);
    if (!s) { ih_set_error("%s: out of memory", dir); return IH_ERR_IO; }
    io_set_init(&s->s, dir, hooks);
    *out = s;
    return IH_OK;
}

FILE *ih_file_set_open(ih_file_set *s, const char *name) {
    if (!s || !name) { ih_set_error("ih_file_set_open: a NULL argument"); return NULL; }
    if (name_ok("ih_file_set_open", ".", name) != IH_OK) return NULL;
    return io_set_open(&s->s, name);
}

ih_status ih_file_set_commit(ih_file_set *s, const char *stale) {
    if (!s) { ih_set_error("ih_file_set_commit: s is NULL"); return IH_ERR_INPUT; }
    int rc = io_set_commit(&s->s, stale);
    free(s);
    return rc == 0 ? IH_OK : IH_ERR_IO;
}

void ih_file_set_abort(ih_file_set *s) {
    if (!s) return;
    io_set_abort(&s->s);
    free(s);
}

ih_status ih_dir_recover(const char *dir) {
    if (!dir) { ih_set_error("ih_dir_recover: dir is NULL"); return IH_ERR_INPUT; }
    return io_run_recover(dir) == 0 ? IH_OK : IH_ERR_IO;
}

ih_status ih_read_text(const char *path, const char *kind, char **text, size_t *len) {
    if (!text) { ih_set_error("ih_read_text: text is NULL"); return IH_ERR_INPUT; }
    *text = NULL;
    if (!path) { ih_set_error("ih_read_text: path is NULL"); return IH_ERR_INPUT; }
    char err[8192];
    size_t n = 0;
    if (core_read_text(path, kind ? kind : "input", text, &n, err, sizeof err) != 0) {
        ih_set_error("%s", err);
        return IH_ERR_INPUT;
    }
    if (len) *len = n;
    return IH_OK;
}

ih_status ih_csv_read_sized(const char *path, const char *kind, int ncol_min, int ncol_max, int flags, ih_csv *out,
                            size_t out_size) {
    if (!out || !path) { ih_set_error("ih_csv_read: %s is NULL", out ? "path" : "out"); return IH_ERR_INPUT; }
    if (ih_check_size("ih_csv_read", "the table (out_size)", out_size, sizeof *out) != IH_OK) return IH_ERR_INPUT;
    char err[8192];
    if (core_csv_read(path, kind ? kind : "table", ncol_min, ncol_max, flags, out, err, sizeof err) != 0) {
        ih_set_error("%s", err);
        return IH_ERR_INPUT;
    }
    return IH_OK;
}

int ih_csv_col(const ih_csv *c, const char *name) { return c && name ? core_csv_col(c, name) : -1; }
void ih_csv_free(ih_csv *c) { if (c) core_csv_free(c); }

int ih_parse_double(const char *s, double *out) { return s && out ? core_parse_double(s, out) : -1; }
int ih_parse_long(const char *s, long lo, long hi, long *out) { return s && out ? core_parse_long(s, lo, hi, out) : -1; }
const char *ih_echo(const char *s, char *buf, size_t len) {
    if (!s) return "(NULL)";
    return buf && len >= IH_ECHO_LEN ? core_echo(s, buf, len) : s;
}
unsigned long long ih_fnv(unsigned long long h, const void *p, size_t n) { return p ? core_fnv(h, p, n) : h; }
unsigned long long ih_fnv_file(unsigned long long h, const char *path) { return core_fnv_file(h, path); }
