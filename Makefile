# ihsim build. `make` builds build/ihsim; `make test` installs missing Debian packages, builds and
# runs every test; `make demo` runs the shipped bump scenario for U1 and C1; `make asan` runs the
# whole suite under AddressSanitizer + UndefinedBehaviorSanitizer.
CC      ?= cc
BUILD   ?= build
OPT     ?= -O2
SAN     ?=
CFLAGS  ?= $(OPT) -g
CFLAGS  += -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Werror -Wshadow -Wno-unused-parameter \
           -Iinclude -Isrc -MMD -MP $(SAN)
LDLIBS  = -lsundials_cvode -lsundials_kinsol -lsundials_nvecserial -lsundials_sunlinsoldense \
          -lsundials_sunmatrixdense -linih -llapack -lm
LDFLAGS += $(SAN) -Wl,-z,now   # bind shared-library symbols at start-up, not inside the first timed run

LIB_SRC  := $(sort $(filter-out src/cli/%,$(wildcard src/*/*.c)))
CLI_SRC  := $(sort $(wildcard src/cli/*.c))
TEST_SRC := $(sort $(wildcard tests/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ  := $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
TEST_OBJ := $(TEST_SRC:%.c=$(BUILD)/obj/%.o)

.PHONY: all deps test demo asan clean models docs figures bench
all: $(BUILD)/ihsim

deps:
	@tools/deps.sh

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libihsim.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/ihsim: $(CLI_OBJ) $(BUILD)/libihsim.a
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/bench: $(BUILD)/obj/bench/bench.o $(BUILD)/libihsim.a
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/test_ihsim: $(TEST_OBJ) $(BUILD)/libihsim.a
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

test: deps
	@$(MAKE) --no-print-directory $(BUILD)/ihsim $(BUILD)/test_ihsim
	@IHSIM_BIN=$(BUILD)/ihsim IHSIM_TMP=$(BUILD)/test_tmp $(BUILD)/test_ihsim

# Speed and memory on one core per run (release build, shipped default tolerances); never in `make test`.
bench: deps
	@$(MAKE) --no-print-directory $(BUILD)/ihsim $(BUILD)/bench
	@$(BUILD)/bench

demo: deps
	@IHSIM_WITH_GNUPLOT=1 tools/deps.sh
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@tools/demo.sh $(BUILD)/ihsim

asan: deps
	@$(MAKE) --no-print-directory BUILD=build/asan OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" test

# Suspension files are the output of `ihsim size` on models/designs/ (the *bar files match C1).
DESIGNS := $(sort $(wildcard models/designs/*.ini))
models: $(BUILD)/ihsim
	@for f in $(filter-out %bar.ini,$(DESIGNS)) $(filter %bar.ini,$(DESIGNS)); do \
	  $(BUILD)/ihsim size $$f -o models/suspensions/$$(basename $$f) || exit 1; done

figures: deps
	@IHSIM_WITH_GNUPLOT=1 tools/deps.sh
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@tools/figures.sh $(BUILD)/ihsim $(BUILD)/figures

docs: $(BUILD)/ihsim
	$(BUILD)/ihsim keys > docs/FILES.md

clean:
	rm -rf build

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BUILD)/obj/bench/bench.d
