/* libFuzzer target: the INI loading path. The first byte picks the file kind (vehicle, suspension,
 * scenario, design input, or a --set assignment on a loaded model); the rest is the text. Every
 * input must end in IH_OK or a clean error with a message, never a crash, a hang or a sanitizer
 * report. Run by make fuzz (fuzz/README.md). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "io/model_files.h"

static char *text_of(const uint8_t *data, size_t size) {
    char *t = malloc(size + 1);
    if (!t) abort();
    memcpy(t, data, size);
    t[size] = '\0';
    return t;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1) return 0;
    int kind = data[0] % 5;
    char *t = text_of(data + 1, size - 1);
    /* an embedded NUL ends the text here; the loaders' own NUL check is the file reader's */
    def_vehicle v;
    def_suspension s;
    def_scenario c;
    ih_status st = IH_OK;
    switch (kind) {
    case 0: st = ih_vehicle_load_src("fuzz_vehicle.ini", t, NULL, 0, &v); break;
    case 1: st = ih_suspension_load_src("fuzz_suspension.ini", t, NULL, 0, &s); break;
    case 2: st = ih_scenario_load_src("fuzz_scenario.ini", t, 1, NULL, 0, &c); break;
    case 3: st = ih_suspension_load_design_src("fuzz_design.ini", t, &s); break;
    case 4: {
        const char *sets[1] = { t };
        st = ih_scenario_load_src("fuzz_scenario.ini", "[scenario]\nspeed_kmh = 40\nduration_s = 1\n", 1, sets, 1, &c);
        break;
    }
    }
    if (st != IH_OK && ih_last_error()[0] == '\0') abort(); /* an error without a message */
    free(t);
    return 0;
}
