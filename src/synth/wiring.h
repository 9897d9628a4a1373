/* The space of interconnections (issue 14, docs/SYNTHESIS.md): a strut type per corner (A twin
 * gas, B single gas) and a partition of the 12 ports (1, 3, 4 of each strut) into lines; a line
 * of two or more ports joins ports of one medium and of different struts. Wirings are numbered
 * (type combination first, then the oil partition, then the gas partition), written as canonical
 * strings that read back, mirrored left-right, and turned into design inputs for ihsim size. */
#ifndef IH_SYNTH_WIRING_H
#define IH_SYNTH_WIRING_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

#define SY_NSTRUT 4     /* the synthesis enumerates the wirings of four struts (two axles) */
#define SY_NPORT 12     /* port p of corner c is index 3 c + k, k = 0, 1, 2 for ports 1, 3, 4 */
#define SY_MAXLINE 12

typedef struct sy_line { int n; int port[4]; } sy_line; /* port indices, ascending */

typedef struct sy_wiring {
    char types[5];      /* "ABBA": fl fr rl rr */
    int nline;          /* lines of two or more ports */
    sy_line line[SY_MAXLINE];
} sy_wiring;

/* Port helpers: corner, port number (1, 3, 4), medium (1 gas, 0 oil) for the types. */
int sy_port_corner(int p);
int sy_port_number(int p);
int sy_port_gas(const char *types, int p);

/* Number of wirings of one type combination (tc = 0..15, AAAA..BBBB with bit 3 - c for corner c
 * set for B), and of the whole space. */
long sy_count_types(int tc);
long sy_count_all(void);

/* The space's partitions, listed once (a few hundred kB), so that wiring i is found directly. */
typedef struct sy_space sy_space;
sy_space *sy_space_new(void);
void sy_space_free(sy_space *sp);
long sy_space_size(const sy_space *sp);
/* The index range [lo, hi) of the wirings of one type string ("ABBA"). 0, or -1 for a bad string. */
int sy_space_types_range(const sy_space *sp, const char *types, long *lo, long *hi);
/* The wiring with global index i (0 .. size - 1). 0, or -1 out of range. */
int sy_space_wiring(const sy_space *sp, long i, sy_wiring *w);

/* The left-right mirror (fl <-> fr, rl <-> rr, types and ports carried along). */
void sy_mirror(const sy_wiring *w, sy_wiring *m);
/* Canonical string: "TYPES:" then the lines, ports sorted, lines sorted, comma-separated, e.g.
 * "BBBB:fl1-rr3,fr1-rl3,fl3-rr1,fr3-rl1" ("BBBB:" for no pipes). */
void sy_string(const sy_wiring *w, char *out, size_t len);
/* 1 if w is its mirror class's representative (its string is not above the mirror's). */
int sy_is_canonical(const sy_wiring *w);
/* Parse a canonical (or any well-formed) string; 0, or -1 with ih_last_error. */
int sy_parse(const char *s, sy_wiring *w);
/* Pipes (a line of k ports is k - 1 pipes, chained in port order). */
int sy_pipes(const sy_wiring *w);

/* A design input for ihsim size: the template's [design] (loads, geometry, targets) and fluid with
 * this wiring's strut types and pipes (lengths by layout: 2.5 m across an axle, 5.5 m along a
 * side, 6.0 m diagonally, as the shipped designs; diameters by medium from [design]). */
int sy_design(const sy_wiring *w, const def_suspension *templ, def_suspension *out);
/* The wiring of a suspension or design file (for the paper's names). 0, or -1 if a pipe's ports
 * form a line the space does not contain (two ports of one strut). */
int sy_from_suspension(const def_suspension *s, sy_wiring *w);

#endif
