# ihsim build. `make` builds build/ihsim and the libraries (it installs nothing: a missing Debian
# package stops it with one line naming `make deps`); `make test` and `make demo` install what is
# missing, build and run every test / the shipped bump scenario for U1 and C1; `make asan` runs the
# suite under AddressSanitizer + UndefinedBehaviorSanitizer, `make tsan` the threaded test under
# ThreadSanitizer; `make test TESTS=name` runs the tests whose names contain `name`;
# `make install PREFIX=...` / `make uninstall PREFIX=...`, `make install-test`, `make fresh-test`
# (fresh Debian roots, root only), `make bench`, `make fuzz`, `make figures`, `make man`;
# `make clean` keeps build/deps, `make distclean` removes it.
#
# SUNDIALS: SUNDIALS_DIR=/prefix uses that installation (6.4+ or 7.x with KLU); IHSIM_SUNDIALS=system
# uses Debian's libsundials-dev; otherwise the build makes an optimised copy of the current major
# once, into $(DEPS)/sundials (tools/build_sundials.sh). Your CFLAGS and LDFLAGS are added to ihsim's own.
CC       ?= cc
BUILD    ?= build
DEPS     ?= build/deps
PREFIX   ?= /usr/local
CFLAGS   ?= -O2 -g
WERROR   ?= -Werror
SAN      ?=
IH_CPPFLAGS = -std=c11 -D_DEFAULT_SOURCE -Iinclude -Isrc $(SUN_CFLAGS) -MMD -MP
IH_WARN     = -Wall -Wextra -Wshadow -Wno-unused-parameter $(WERROR)
ALL_CFLAGS  = $(IH_CPPFLAGS) $(IH_WARN) -fPIC -fvisibility=hidden $(CFLAGS) $(SAN)
ALL_LDFLAGS = $(SUN_LDFLAGS) $(LDFLAGS) $(SAN) -Wl,-z,now
SYS_LIBS    = -ljansson -linih -llapack -lm -lpthread
LDLIBS      = $(SUN_LIBS) $(SYS_LIBS)

# Configuration, while make reads this file and before it builds anything, in this order:
# 1. the Debian packages the goals need (tools/deps.sh groups): installed for the goals that install
#    (the README's `make demo`, `make test`, `make deps`, ...), otherwise checked, and a missing one
#    stops make with one line naming it and `make deps`; a failed install stops it with one line too;
# 2. SUNDIALS (tools/sundials_config.sh: SUNDIALS_DIR, IHSIM_SUNDIALS=system, or the private copy
#    it builds once, rebuilt when its recorded options or contents differ), into $(BUILD)/sundials.mk;
# 3. $(BUILD)/flags: compiler, its version and every flag; objects and links depend on it, so a change
#    of CC, CFLAGS, SAN, WERROR, LDFLAGS or SUNDIALS rebuilds that build folder.
# `make -n`/`-q` install and build nothing here: they check, and stop when SUNDIALS is not built yet.
NOCONF_GOALS  := clean distclean help fresh-test uninstall
INSTALL_GOALS := test demo bench bench-compare asan tsan fuzz figures slurm-test install-test deps
IH_GOALS      := $(or $(MAKECMDGOALS),all)
IH_DRYRUN     := $(if $(findstring n,$(firstword -$(MAKEFLAGS)))$(findstring q,$(firstword -$(MAKEFLAGS))),1)
SUNDIALS_MK   := $(BUILD)/sundials.mk
.DEFAULT_GOAL := all
# the package groups of the goals asked for (tools/deps.sh)
IH_GROUPS := build $(if $(filter test asan tsan install-test deps,$(IH_GOALS)),test) \
  $(if $(filter demo figures,$(IH_GOALS)),demo) $(if $(filter fuzz,$(IH_GOALS)),clang) \
  $(if $(filter slurm-test,$(IH_GOALS)),slurm)
IH_DEPS_ENV := CC='$(CC)' IHSIM_SUNDIALS='$(IHSIM_SUNDIALS)'
# `make clean all`: the clean runs first, here, in a make of its own, so that configuring and building
# see the cleaned tree (make's view of the files would otherwise predate the clean)
IH_CLEANS := $(filter clean distclean,$(MAKECMDGOALS))
ifeq ($(MAKELEVEL)$(if $(IH_CLEANS),,x)$(if $(filter-out $(IH_CLEANS),$(MAKECMDGOALS)),,x),0)
  $(shell $(MAKE) --no-print-directory $(IH_CLEANS) BUILD='$(BUILD)' DEPS='$(DEPS)' >&2)
  IH_CLEANED := 1
endif
ifneq ($(words $(BUILD) $(DEPS)),2)
  $(error BUILD='$(BUILD)' and DEPS='$(DEPS)' must be folders without spaces)
endif
ifneq ($(filter-out $(NOCONF_GOALS),$(IH_GOALS)),)
  ifneq ($(and $(filter $(INSTALL_GOALS),$(IH_GOALS)),$(if $(IH_DRYRUN),,1)),)
    IH_DEPS_MSG := $(shell m=$$($(IH_DEPS_ENV) tools/deps.sh $(IH_GROUPS)) || echo "$${m:-deps: tools/deps.sh failed}")
  else
    IH_DEPS_MSG := $(shell $(IH_DEPS_ENV) tools/deps.sh --why build)
  endif
  $(if $(strip $(IH_DEPS_MSG)),$(error $(strip $(IH_DEPS_MSG))))
  ifneq ($(filter-out deps,$(IH_GOALS)),)
    $(shell mkdir -p $(BUILD))
    IH_SUN_MSG := $(shell m=$$(SUNDIALS_DIR='$(SUNDIALS_DIR)' IHSIM_SUNDIALS='$(IHSIM_SUNDIALS)' IHSIM_SUNDIALS_NOBUILD=$(IH_DRYRUN) \
      tools/sundials_config.sh $(DEPS) $(SUNDIALS_MK)) || echo "$${m:-sundials: tools/sundials_config.sh failed}")
    $(if $(strip $(IH_SUN_MSG)),$(error $(strip $(IH_SUN_MSG))))
    include $(SUNDIALS_MK)
    IH_FLAGS := $(CC) [$(shell $(CC) --version 2>/dev/null | head -n 1)] $(ALL_CFLAGS) | $(ALL_LDFLAGS) | $(LDLIBS)
    ifeq ($(IH_DRYRUN),)
      ifneq ($(file <$(BUILD)/flags),$(IH_FLAGS))
        $(file >$(BUILD)/flags,$(IH_FLAGS))
      endif
    endif
  endif
endif
FLAGS := $(BUILD)/flags
# recreated when `make clean all` removed it after it was read
$(FLAGS):
	@mkdir -p $(dir $@)
	$(file >$@,$(IH_FLAGS))
ifneq ($(filter install,$(IH_GOALS)),)
  IH_PREFIX_MSG := $(shell DESTDIR='$(DESTDIR)' tools/install.sh --check '$(PREFIX)')
  $(if $(IH_PREFIX_MSG),$(error $(IH_PREFIX_MSG)))
endif
# Goals that recurse into this Makefile (test, demo, asan, ...) or clean, asked for together, run one
# after the other at the top level (each still builds in parallel with -j): `make -j2 demo test` must
# not compile every object twice at once, nor `make clean all` link while clean deletes.
ifeq ($(MAKELEVEL),0)
  ifneq ($(word 2,$(filter $(INSTALL_GOALS) clean distclean install,$(MAKECMDGOALS))),)
    .NOTPARALLEL:
  endif
endif

LIB_SRC  := $(sort $(filter-out src/cli/%,$(wildcard src/*/*.c)))
CLI_SRC  := $(sort $(wildcard src/cli/*.c))
TEST_SRC := $(sort $(wildcard tests/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ  := $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
TEST_OBJ := $(TEST_SRC:%.c=$(BUILD)/obj/%.o)
# the soname's number, from the header (IH_SOVERSION): libihsim.so.5; tools/install.sh reads it there too
SOVERSION := $(shell sed -n 's/^\#define IH_SOVERSION \([0-9]*\).*/\1/p' include/ihsim/ihsim.h)
EXCLUDE_LIBS := -Wl,--exclude-libs,ALL
SUN_ARCHIVES := $(filter %.a,$(SUN_LIBS))   # a rebuilt private SUNDIALS relinks everything

.PHONY: all deps test test-run demo docs-numbers asan clean distclean models docs figures bench bench-compare install uninstall \
  install-test fresh-test man fuzz examples tsan slurm-test help pyabi
all: $(BUILD)/ihsim $(BUILD)/libihsim.so

deps:
	@echo "deps: the Debian packages of the build and the tests are installed"

$(BUILD)/obj/%.o: %.c $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

# The CLI is a client of the public API: src/cli/ compiles with -Iinclude only (no -Isrc, no
# SUNDIALS), so a CLI file that includes a private header of the library does not build; its own
# headers are included by their plain names (test_cli_public_includes checks both).
CLI_CFLAGS = -std=c11 -D_DEFAULT_SOURCE -Iinclude -MMD -MP $(IH_WARN) -fPIC -fvisibility=hidden $(CFLAGS) $(SAN)
$(BUILD)/obj/src/cli/%.o: src/cli/%.c $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CLI_CFLAGS) -c $< -o $@

$(BUILD)/libihsim.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $(LIB_OBJ)

# The private SUNDIALS is linked in statically (position-independent) and its symbols kept local
# (--exclude-libs), so libihsim.so needs nothing from the build tree and no RUNPATH into it.
$(BUILD)/libihsim.so: $(LIB_OBJ) $(FLAGS) $(SUN_ARCHIVES)
	$(CC) -shared -Wl,-soname,libihsim.so.$(SOVERSION) $(ALL_LDFLAGS) $(LIB_OBJ) $(LDLIBS) \
	  $(if $(filter private,$(SUN_MODE)),$(EXCLUDE_LIBS)) -o $@

$(BUILD)/ihsim: $(CLI_OBJ) $(BUILD)/libihsim.a $(FLAGS) $(SUN_ARCHIVES)
	$(CC) $(ALL_LDFLAGS) $(CLI_OBJ) $(BUILD)/libihsim.a $(LDLIBS) -o $@

$(BUILD)/bench: $(BUILD)/obj/bench/bench.o $(BUILD)/libihsim.a $(FLAGS) $(SUN_ARCHIVES)
	$(CC) $(ALL_LDFLAGS) $(filter %.o %.a,$^) $(LDLIBS) -o $@

$(BUILD)/test_ihsim: $(TEST_OBJ) $(BUILD)/obj/src/cli/report_svg.o $(BUILD)/libihsim.a $(FLAGS) $(SUN_ARCHIVES)
	$(CC) $(ALL_LDFLAGS) $(filter %.o %.a,$^) $(LDLIBS) -o $@

$(BUILD)/embed: $(BUILD)/obj/examples/embed.o $(BUILD)/libihsim.a $(FLAGS) $(SUN_ARCHIVES)
	$(CC) $(ALL_LDFLAGS) $(filter %.o %.a,$^) $(LDLIBS) -o $@

examples: $(BUILD)/embed

# The README's test command: dependencies, a -Werror build, the suite, the embedding example.
test:
	@$(MAKE) --no-print-directory WERROR=-Werror test-run

test-run: $(BUILD)/ihsim $(BUILD)/test_ihsim $(BUILD)/embed $(BUILD)/libihsim.so
	@IHSIM_PY_ENV='$(IHSIM_PY_ENV)' IHSIM_BIN=$(BUILD)/ihsim IHSIM_TMP=$(BUILD)/test_tmp IHSIM_LIB=$(BUILD)/libihsim.so IHSIM_EMBED=$(BUILD)/embed \
	  $(BUILD)/test_ihsim $(TESTS)

# Speed and memory on one core per run (release build, shipped default tolerances); never in `make test`.
bench:
	@$(MAKE) --no-print-directory $(BUILD)/ihsim $(BUILD)/bench
	@$(BUILD)/bench

# The same with revision REV (as it was shipped) as the baseline, interleaved in one session.
bench-compare:
	@test -n "$(REV)" || { echo "usage: make bench-compare REV=<git revision>"; exit 2; }
	@$(MAKE) --no-print-directory $(BUILD)/ihsim $(BUILD)/bench
	@tools/bench_compare.sh $(REV)

demo:
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@tools/demo.sh $(BUILD)/ihsim

# The README's figures from program output (marked <!-- num:NAME -->...<!-- /num -->), recomputed
# from real runs and rewritten (tools/docs_numbers.py; test_docs_numbers checks the demo's in make test).
docs-numbers:
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@/usr/bin/python3 tools/docs_numbers.py --bin $(BUILD)/ihsim --out $(BUILD)/docs_numbers --write

asan:
	@$(MAKE) --no-print-directory BUILD=build/asan CFLAGS="-O1 -g" WERROR=-Werror \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
	  IHSIM_PY_ENV="LD_PRELOAD=$$($(CC) -print-file-name=libasan.so) ASAN_OPTIONS=detect_leaks=0" test-run

# libFuzzer (clang) on the INI loaders, the .tir reader, the public API (load, set, a 0.2 s run)
# and the option parsing of every subcommand, FUZZ_SECONDS each (default 60).
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := fuzz_ini fuzz_tir fuzz_api fuzz_cli
fuzz:
	@$(MAKE) --no-print-directory BUILD=build/fuzz CC=clang CFLAGS="-O1 -g" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fsanitize=fuzzer-no-link" $(FUZZ_TARGETS:%=build/fuzz/%)
	@FUZZ_SECONDS=$(FUZZ_SECONDS) tools/fuzz.sh build/fuzz

.PRECIOUS: $(BUILD)/obj/fuzz/%.o
$(BUILD)/fuzz_%: $(BUILD)/obj/fuzz/fuzz_%.o $(BUILD)/libihsim.a
	$(CC) $(ALL_LDFLAGS) -fsanitize=fuzzer $^ $(LDLIBS) -o $@
# the options target links the subcommands (without main)
$(BUILD)/fuzz_cli: $(BUILD)/obj/fuzz/fuzz_cli.o $(filter-out $(BUILD)/obj/src/cli/main.o,$(CLI_OBJ)) $(BUILD)/libihsim.a
	$(CC) $(ALL_LDFLAGS) -fsanitize=fuzzer $^ $(LDLIBS) -o $@

# ihsim synth as a Slurm job array on a real single-node cluster started for the test (root/sudo).
slurm-test:
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@tools/slurm_test.sh $(BUILD)/ihsim

# Two runs at once in two threads under ThreadSanitizer (the library's reentrancy).
tsan:
	@$(MAKE) --no-print-directory BUILD=build/tsan CFLAGS="-O1 -g" WERROR=-Werror SAN="-fsanitize=thread" \
	  TESTS=reentrant test-run

# make install PREFIX=P (DESTDIR honoured): the program, the library with SUNDIALS inside, headers,
# ihsim.pc, the Python package, plot tools, models, scenarios, docs and the man page (tools/install.sh);
# make uninstall PREFIX=P removes exactly what the manifest lists; make install-test proves that an
# installed copy stands on its own (build tree deleted).
install: $(BUILD)/ihsim $(BUILD)/libihsim.a $(BUILD)/libihsim.so
	@DESTDIR='$(DESTDIR)' tools/install.sh '$(BUILD)' '$(PREFIX)' '$(SUN_MODE)' '$(SUN_LIBDIR)' '$(SUN_STATIC_NAMES)' '$(SUN_PC_PRIVATE)'

uninstall:
	@DESTDIR='$(DESTDIR)' tools/uninstall.sh '$(PREFIX)'

install-test:
	@tools/install_test.sh

# The README's two commands on fresh Debian roots (mmdebstrap, chroot; root): BASES="a b c" (default a b).
fresh-test:
	@tools/fresh_test.sh $(BASES)

man: $(BUILD)/ihsim
	@tools/gen_man.sh $(BUILD)/ihsim > $(BUILD)/ihsim.1 && echo "man page: $(BUILD)/ihsim.1 (man -l $(BUILD)/ihsim.1)"

# Suspension files are the output of `ihsim size` on models/designs/ (the *bar files match C1);
# the multi-axle ones (models/designs/multiaxle/) go to models/suspensions/multiaxle/, out of the
# two-axle tools' globs.
DESIGNS := $(sort $(wildcard models/designs/*.ini))
MULTIAXLE_DESIGNS := $(sort $(wildcard models/designs/multiaxle/*.ini))
models: $(BUILD)/ihsim
	@for f in $(filter-out %bar.ini,$(DESIGNS)) $(filter %bar.ini,$(DESIGNS)); do \
	  $(BUILD)/ihsim size $$f -o models/suspensions/$$(basename $$f) || exit 1; done
	@for f in $(MULTIAXLE_DESIGNS); do \
	  $(BUILD)/ihsim size $$f -o models/suspensions/multiaxle/$$(basename $$f) || exit 1; done

figures:
	@$(MAKE) --no-print-directory $(BUILD)/ihsim
	@tools/figures.sh $(BUILD)/ihsim $(BUILD)/figures

docs: $(BUILD)/ihsim pyabi
	$(BUILD)/ihsim keys > docs/FILES.md

# the Python package's ctypes mirror of the public headers (python/tests/test_abi.py checks it)
PUBLIC_HEADERS := $(sort $(wildcard include/ihsim/*.h))
pyabi:
	@/usr/bin/python3 tools/gen_pyabi.py $(PUBLIC_HEADERS) > python/ihsim/_abi.py.tmp && mv python/ihsim/_abi.py.tmp python/ihsim/_abi.py

# clean keeps $(DEPS) (the private SUNDIALS, minutes to rebuild); distclean removes it too.
clean:
	@$(if $(IH_CLEANED),exit 0;) d=$$(realpath -m '$(DEPS)'); for f in build/* build/.[!.]* '$(BUILD)'; do \
	  [ -e "$$f" ] && [ "$$(realpath -m "$$f")" != "$$d" ] && [ "$$(realpath -m "$$f")" != "$$(realpath -m build)" ] && rm -rf "$$f"; done; true

distclean:
	@$(if $(IH_CLEANED),exit 0;) rm -rf build $(DEPS)

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BUILD)/obj/bench/bench.d $(BUILD)/obj/examples/embed.d \
  $(wildcard $(BUILD)/obj/fuzz/*.d)

help:
	@sed -n '1,/^$$/{/^#/s/^# \{0,1\}//p}' Makefile
