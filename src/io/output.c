/* Safe output files. Invariant: the final path only ever holds a complete file. */
#include "io/output.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/model_files.h"

int io_mkdirs(const char *dir) {
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
                ih_set_error("%s: cannot create directory: %s", buf, strerror(errno));
                return -1;
            }
            *p = c;
            if (c == '\0') break;
        }
    }
    return 0;
}

int io_open(io_file *o, const char *dir, const char *name) {
    snprintf(o->path, sizeof o->path, "%s/%s", dir, name);
    snprintf(o->tmp, sizeof o->tmp, "%s/.%s.tmp.%ld", dir, name, (long)getpid());
    o->f = fopen(o->tmp, "w");
    if (!o->f) {
        ih_set_error("%s: cannot write: %s", o->tmp, strerror(errno));
        return -1;
    }
    return 0;
}

int io_commit(io_file *o) {
    int bad = ferror(o->f);
    if (fclose(o->f) != 0) bad = 1;
    o->f = NULL;
    if (bad) {
        ih_set_error("%s: write failed", o->tmp);
        remove(o->tmp);
        return -1;
    }
    if (rename(o->tmp, o->path) != 0) {
        ih_set_error("%s: cannot rename to %s: %s", o->tmp, o->path, strerror(errno));
        remove(o->tmp);
        return -1;
    }
    return 0;
}

void io_abort(io_file *o) {
    if (o->f) fclose(o->f);
    o->f = NULL;
    remove(o->tmp);
}

void io_json_string(FILE *f, const char *s) {
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
        else fputc(*s, f);
    }
    fputc('"', f);
}
