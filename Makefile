# uvtrace - plain GNU make. `make help` lists the targets.
#
# User flags (CFLAGS, CXXFLAGS, LDFLAGS, CPPFLAGS) are kept apart from the
# flags uvtrace requires, which come after them on every command line: so
# `make CFLAGS='-O3 -ffp-contract=fast'` cannot turn contraction on or change
# the language standard (tests/make-check.sh checks it).

SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -c

VERSION := $(shell sed -n 's/^\#define UVT_VERSION_STRING "\(.*\)"/\1/p' include/uvtrace/version.h)
SOVERSION := $(word 1,$(subst ., ,$(VERSION)))

PREFIX ?= /usr/local
DESTDIR ?=
LIBDIR ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
BINDIR ?= $(PREFIX)/bin
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig

CC ?= cc
CXX ?= c++
CFLAGS ?= -O2 -g
CXXFLAGS ?= -O2 -g

# REAL=double (default) or REAL=float: the precision of uvt_real.
REAL ?= double
# The two precisions lay out every struct differently, so they are two
# libraries that install side by side: libuvtrace (uvtrace.pc, the command
# uvtrace) and libuvtrace-float (uvtrace-float.pc, uvtrace-float). Both use
# the same headers and the same OpenImageIO module, which holds no uvt_real.
ifeq ($(REAL),float)
  REAL_DEF := -DUVT_REAL_FLOAT=1
  LIBNAME := uvtrace-float
  OTHER_LIBNAME := uvtrace
else ifeq ($(REAL),double)
  REAL_DEF :=
  LIBNAME := uvtrace
  OTHER_LIBNAME := uvtrace-float
else
  $(error REAL must be double or float, not '$(REAL)')
endif

# BUILD: where objects go (one subfolder per precision).
BUILD ?= build

# SAN=1: AddressSanitizer + UndefinedBehaviorSanitizer, no recovery.
SAN ?= 0
ifeq ($(SAN),1)
  SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  B := $(BUILD)/$(REAL)-san
else
  SAN_FLAGS :=
  B := $(BUILD)/$(REAL)
endif

# SIMD=portable: the BVH's box and packet tests in plain C99, not SSE2/AVX2 (lib/bvh.h),
# built in their own folder (build/double-portable, ...).
SIMD ?= auto
ifeq ($(SIMD),portable)
  B := $(B)-portable
  REAL_DEF += -DUVT_SIMD_PORTABLE=1
else ifneq ($(SIMD),auto)
  $(error SIMD must be auto or portable, not '$(SIMD)')
endif
# SIMD=auto on x86-64: lib/bvh_traverse_avx2.c is built with -mavx2 (that
# object only; no -mfma) and UVT_BVH_AVX2 tells lib/bvh_dispatch.c to run it
# on CPUs with AVX2 (tests/test_bvh.c then expects that path to run).
# Elsewhere that file compiles to nothing.
ifeq ($(SIMD),auto)
  AVX2_FLAGS := $(shell $(CC) -dM -E -x c /dev/null 2>/dev/null | grep '__x86_64__' >/dev/null && \
                  $(CC) -mavx2 -E -x c /dev/null >/dev/null 2>&1 && echo -mavx2)
endif
AVX2_DEF := $(if $(AVX2_FLAGS),-DUVT_BVH_AVX2=1)

# WITH_OIIO=1 reads and writes PNG, JPEG, EXR, ... through OpenImageIO.
# Default: on when pkg-config finds it.
HAVE_OIIO := $(shell pkg-config --exists OpenImageIO 2>/dev/null && echo 1 || echo 0)
WITH_OIIO ?= $(HAVE_OIIO)
HAVE_GLFW := $(shell pkg-config --exists glfw3 gl 2>/dev/null && echo 1 || echo 0)
WITH_GLFW ?= $(HAVE_GLFW)

WARN := -std=c99 -pedantic -Wall -Wextra -Wshadow -Wstrict-prototypes \
        -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wundef -Wvla \
        -Wwrite-strings -Wold-style-definition
CXXWARN := -std=c++17 -Wall -Wextra
ifeq ($(WERROR),1)
  WARN += -Werror
  CXXWARN += -Werror
endif

REQ_CFLAGS := $(WARN) -ffp-contract=off -fPIC -pthread $(REAL_DEF) $(AVX2_DEF) $(SAN_FLAGS)
REQ_CXXFLAGS := $(CXXWARN) -ffp-contract=off -fPIC -pthread $(REAL_DEF) $(SAN_FLAGS)
LIB_CPPFLAGS := -Iinclude -Ilib -D_POSIX_C_SOURCE=200809L
PUB_CPPFLAGS := -Iinclude -D_POSIX_C_SOURCE=200809L

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(patsubst lib/%.c,$(B)/obj/%.o,$(LIB_SRC))
LIBS := -lm -pthread
# OpenImageIO is not linked into libuvtrace: lib/imageio_oiio.cpp becomes the
# module $(MODULE) (libuvtrace-oiio.so.VERSION), which lib/oiio_module.c
# dlopen()s the first time a format needs it. It is built beside the
# libraries and installed into $(LIBDIR). dlopen is in glibc's libc since
# 2.34; -ldl only where it is not.
MODULE_NAME := libuvtrace-oiio.so.$(VERSION)
MODULE := $(B)/$(MODULE_NAME)
ifeq ($(WITH_OIIO),1)
  OIIO_CFLAGS := $(shell pkg-config --cflags OpenImageIO)
  OIIO_LIBS := $(shell pkg-config --libs OpenImageIO)
  OIIO_VERSION := $(shell pkg-config --modversion OpenImageIO)
  DL_HASH := \#
  DL_LIBS := $(shell printf '$(DL_HASH)include <dlfcn.h>\nint main(void) { return dlopen("x", 0) != 0; }\n' | \
               $(CC) -x c - -o /dev/null >/dev/null 2>&1 || echo -ldl)
  LIBS += $(DL_LIBS)
  LIB_CPPFLAGS += -DUVT_WITH_OIIO=1 -DUVT_OIIO_VERSION='"$(OIIO_VERSION)"' \
                  -DUVT_MODULE_NAME='"$(MODULE_NAME)"' -DUVT_MODULE_LIBDIR='"$(LIBDIR)"'
  OIIO_MODULE := $(MODULE)
endif

STATIC := $(B)/lib$(LIBNAME).a
SHARED := $(B)/lib$(LIBNAME).so.$(VERSION)
SONAME := lib$(LIBNAME).so.$(SOVERSION)
PC := $(B)/$(LIBNAME).pc
CLI := $(B)/uvtrace

CLI_SRC := $(wildcard cli/*.c)
CLI_OBJ := $(patsubst cli/%.c,$(B)/cli/%.o,$(CLI_SRC))
ifeq ($(WITH_GLFW),1)
  GLFW_CFLAGS := $(shell pkg-config --cflags glfw3 gl)
  GLFW_LIBS := $(shell pkg-config --libs glfw3 gl)
endif

TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(B)/tests/%,$(TEST_SRC))
TEST_LIBS := $(LIBS) -lquadmath

EXAMPLE_SRC := $(wildcard examples/*.c)
EXAMPLE_BIN := $(patsubst examples/%.c,$(B)/examples/%,$(EXAMPLE_SRC))

HEADERS := include/uvtrace.h $(wildcard include/uvtrace/*.h)

.PHONY: all lib cli examples test test-one test-cli test-preview test-valgrind check-headers check-make check-layout install uninstall \
        test-install run deps bench fuzz clean help textures tables test-examples
.DEFAULT_GOAL := all

all: lib cli examples $(B)/tools/make_textures

lib: $(STATIC) $(SHARED) $(OIIO_MODULE)
cli: $(CLI)
examples: $(EXAMPLE_BIN)

# A change of configuration (precision, OpenImageIO found after `make deps`,
# flags) rebuilds everything: every object depends on this stamp, which is
# rewritten only when the configuration differs from the last build's.
CONFIG := REAL=$(REAL) SAN=$(SAN) AVX2=$(AVX2_FLAGS) OIIO=$(WITH_OIIO) GLFW=$(WITH_GLFW) CC=$(CC) CXX=$(CXX) CFLAGS=$(CFLAGS) CXXFLAGS=$(CXXFLAGS) WERROR=$(WERROR)
STAMP := $(B)/config.stamp
ifneq ($(shell cat $(STAMP) 2>/dev/null),$(CONFIG))
  $(shell mkdir -p $(B) && echo '$(CONFIG)' > $(STAMP))
endif

# The library is compiled with -fvisibility=hidden: only the declarations
# the public headers wrap in UVT_API_BEGIN/UVT_API_END (uvtrace/base.h) are
# exported from libuvtrace.so; the uvt__ internals are not.
$(B)/obj/%.o: lib/%.c $(HEADERS) $(wildcard lib/*.h) $(STAMP) | $(B)/obj
	$(CC) $(CPPFLAGS) $(LIB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) -fvisibility=hidden -c $< -o $@

# The second copy of the BVH traversal (lib/bvh.h: the SIMD paths).
$(B)/obj/bvh_traverse_avx2.o: lib/bvh_traverse_avx2.c lib/bvh_traverse.c $(HEADERS) $(wildcard lib/*.h) $(STAMP) | $(B)/obj
	$(CC) $(CPPFLAGS) $(LIB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) $(AVX2_FLAGS) -fvisibility=hidden -c $< -o $@

$(B)/obj/imageio_oiio.o: lib/imageio_oiio.cpp $(HEADERS) $(wildcard lib/*.h) $(STAMP) | $(B)/obj
	$(CXX) $(CPPFLAGS) $(LIB_CPPFLAGS) $(OIIO_CFLAGS) $(CXXFLAGS) $(REQ_CXXFLAGS) -fvisibility=hidden -c $< -o $@

# The module: every OpenImageIO symbol resolved now (-z defs; not with the
# sanitizers, whose runtime comes from the program). It exports only its
# entry point: -fvisibility=hidden cannot hide the template code that
# OpenImageIO's headers mark visible, so a version script keeps the rest
# local.
$(MODULE): $(B)/obj/imageio_oiio.o | $(B)
	printf '{ global: uvt__oiio_module_v1; local: *; };\n' > $(B)/oiio-module.map
	$(CXX) -shared $(SAN_FLAGS) $(LDFLAGS) -Wl,--version-script=$(B)/oiio-module.map -o $@ $< $(OIIO_LIBS) $(if $(filter 1,$(SAN)),,-Wl,-z,defs)

# Anything linked with the library (the command, tests, examples) finds the
# module beside it at run time, so it is built with the library.
$(STATIC): $(LIB_OBJ) | $(OIIO_MODULE)
	rm -f $@
	$(AR) rcs $@ $^

$(SHARED): $(LIB_OBJ)
	$(CC) -shared -Wl,-soname,$(SONAME) $(SAN_FLAGS) $(LDFLAGS) -o $@ $^ $(LIBS)
	ln -sf lib$(LIBNAME).so.$(VERSION) $(B)/$(SONAME)
	ln -sf $(SONAME) $(B)/lib$(LIBNAME).so

$(B)/cli/%.o: cli/%.c $(HEADERS) $(wildcard cli/*.h) $(STAMP) | $(B)/cli
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(if $(filter 1,$(WITH_GLFW)),-DUVT_WITH_GLFW=1 $(GLFW_CFLAGS)) $(CFLAGS) $(REQ_CFLAGS) -c $< -o $@

$(CLI): $(CLI_OBJ) $(STATIC)
	$(CC) $(CFLAGS) $(REQ_CFLAGS) $(LDFLAGS) -o $@ $(CLI_OBJ) $(STATIC) $(GLFW_LIBS) $(LIBS)

$(B)/tests/%: tests/%.c tests/check.h tests/testutil.h $(STATIC) $(STAMP) | $(B)/tests
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) $< -o $@ $(STATIC) $(TEST_LIBS)

# test_regress.c includes the fuzz harnesses and the CLI's parsers
$(B)/tests/test_regress: $(wildcard tests/fuzz/*.c) $(wildcard cli/*.c) $(wildcard cli/*.h)

$(B)/examples/%: examples/%.c $(STATIC) $(STAMP) | $(B)/examples
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) $< -o $@ $(STATIC) $(LIBS)

# The program that draws the generated textures (textures/README.md).
$(B)/tools/make_textures: textures/make_textures.c $(STATIC) $(STAMP)
	@mkdir -p $(B)/tools
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) $< -o $@ $(STATIC) $(LIBS)

# Rewrites the constant tables of the math core, lib/srgb8_table.h and
# lib/ewa_table.h, from binary128 (lib/tables/gen_tables.c).
tables:
	@mkdir -p $(B)/tools
	$(CC) -std=c99 -O2 lib/tables/gen_tables.c -o $(B)/tools/gen_tables -lquadmath
	$(B)/tools/gen_tables lib

# Redraws textures/uv_grid.png, checker*.png and their PPM copies.
textures: $(B)/tools/make_textures
	$(B)/tools/make_textures textures

$(B)/obj $(B)/cli $(B)/tests $(B)/examples:
	mkdir -p $@

# The test suite: both precisions, every header on its own, the CLI, and an
# install into a temporary DESTDIR.
test:
	@mkdir -p build && rm -f build/results.txt
	@$(MAKE) --no-print-directory test-one REAL=double
	@$(MAKE) --no-print-directory test-one REAL=float
	@$(MAKE) --no-print-directory check-headers
	@$(MAKE) --no-print-directory test-cli
	@$(MAKE) --no-print-directory test-examples
	@$(MAKE) --no-print-directory test-preview
	@$(MAKE) --no-print-directory test-install
	@$(MAKE) --no-print-directory check-make
	@$(MAKE) --no-print-directory check-layout
	@tests/sum-results.sh build/results.txt

test-one: $(TEST_BIN) $(CLI)
	@echo "== unit tests, uvt_real = $(REAL)$(if $(filter 1,$(SAN)), (ASan+UBSan))"
	@mkdir -p build
	@UVT_TEXTURES=textures UVT_SPOT=textures/spot tests/run-tests.sh "unit tests ($(REAL))" $(TEST_BIN) | tee -a build/results.txt

test-cli: $(CLI)
	@echo "== command-line tests"
	@tests/cli/run.sh $(CLI) | tee -a build/results.txt
	@tests/cli/tiles.sh $(CLI) | tee -a build/results.txt
	@tests/cli/explain.sh $(CLI) | tee -a build/results.txt

# Runs every example program; texture_sample's output is checked.
test-examples: $(EXAMPLE_BIN)
	@echo "== the example programs"
	@tests/examples-test.sh $(B)/examples | tee -a build/results.txt

test-preview: $(CLI)
	@echo "== preview window (GLFW) tests"
	@tests/preview/run.sh $(CLI) | tee -a build/results.txt

# The CLI's tests with every uvtrace run under valgrind: a leak or an invalid
# read turns into exit status 99, which the tests report as a failure.
test-valgrind: $(CLI)
	@echo "== command-line tests under valgrind"
	@printf '#!/bin/sh\nexec valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect "%s" "$$@"\n' "$(abspath $(CLI))" > $(B)/uvtrace-valgrind
	@chmod +x $(B)/uvtrace-valgrind
	@UVT_UNDER_VALGRIND=1 tests/cli/run.sh $(B)/uvtrace-valgrind

check-headers: | $(B)
	@echo "== each public header compiles alone, as C99 and as C++"
	@for h in $(HEADERS); do \
	  printf '#include "%s"\nint uvt_header_check_;\n' "$${h#include/}" > $(B)/hdr.c; \
	  $(CC) $(PUB_CPPFLAGS) $(WARN) -Werror $(REAL_DEF) -fsyntax-only $(B)/hdr.c || exit 1; \
	  $(CXX) $(PUB_CPPFLAGS) -x c++ -std=c++11 -Wall -Wextra -Werror $(REAL_DEF) -fsyntax-only $(B)/hdr.c || exit 1; \
	done; \
	printf '#include "uvtrace.h"\nint uvt_header_check_;\n' > $(B)/hdr.c; \
	if $(CC) $(PUB_CPPFLAGS) -ffast-math -fsyntax-only $(B)/hdr.c 2>/dev/null || \
	   $(CC) $(PUB_CPPFLAGS) -ffinite-math-only -fsyntax-only $(B)/hdr.c 2>/dev/null; then \
	  echo "FAIL: uvtrace.h compiled under -ffast-math or -ffinite-math-only (it must refuse with #error)"; \
	  echo "headers: $(words $(HEADERS)) passed, 1 failed" | tee -a build/results.txt; exit 1; \
	fi; \
	echo "headers: $$(( $(words $(HEADERS)) + 1 )) passed, 0 failed" | tee -a build/results.txt

$(B):
	mkdir -p $@

# The .pc file is a build product written for the PREFIX/LIBDIR of this
# `make install` (FORCE: rewritten by every install, never left over from
# an earlier one with another prefix).
FORCE:
$(PC): uvtrace.pc.in FORCE | $(B)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	    -e 's|@NAME@|$(LIBNAME)|' -e 's|@REAL@|$(REAL)|' \
	    -e 's|@VERSION@|$(VERSION)|' -e 's|@CFLAGS@|$(REAL_DEF)|' -e 's|@MODULE_NAME@|$(MODULE_NAME)|' \
	    -e 's|@LIBS_PRIVATE@|$(strip -lm -pthread $(DL_LIBS))|' $< > $@

# After an install as root into a folder the dynamic linker searches (the
# system's, or one listed in /etc/ld.so.conf*), ldconfig makes the new
# library visible to programs at once. Elsewhere (DESTDIR, PREFIX=$$HOME/.local)
# `make install` says what a program then needs.
LDCONFIG ?= ldconfig
LD_DIRS := /lib /usr/lib /lib64 /usr/lib64 $(shell cat /etc/ld.so.conf /etc/ld.so.conf.d/*.conf 2>/dev/null | grep '^/')
RUN_LDCONFIG := $(and $(if $(DESTDIR),,1),$(filter 0,$(shell id -u)),$(filter $(LIBDIR),$(LD_DIRS)))
PC_DIRS := $(subst :, ,$(shell pkg-config --variable pc_path pkg-config 2>/dev/null))
CLI_INSTALLED := $(if $(filter float,$(REAL)),uvtrace-float,uvtrace)

install: lib cli $(PC)
	install -d $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR)/uvtrace $(DESTDIR)$(BINDIR) $(DESTDIR)$(PKGCONFIGDIR)
	install -m 644 include/uvtrace.h $(DESTDIR)$(INCLUDEDIR)/uvtrace.h
	install -m 644 $(wildcard include/uvtrace/*.h) $(DESTDIR)$(INCLUDEDIR)/uvtrace/
	install -m 644 $(STATIC) $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).a
	install -m 755 $(SHARED) $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).so.$(VERSION)
	ln -sf lib$(LIBNAME).so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).so
	install -m 755 $(CLI) $(DESTDIR)$(BINDIR)/$(CLI_INSTALLED)
ifeq ($(WITH_OIIO),1)
	install -m 755 $(MODULE) $(DESTDIR)$(LIBDIR)/$(MODULE_NAME)
endif
	install -m 644 $(PC) $(DESTDIR)$(PKGCONFIGDIR)/$(LIBNAME).pc
ifneq ($(RUN_LDCONFIG),)
	$(LDCONFIG)
else ifneq ($(DESTDIR),)
else ifneq ($(filter $(LIBDIR),$(LD_DIRS)),)
	@echo "installed lib$(LIBNAME) into $(LIBDIR): run 'sudo ldconfig' so that programs find it"
else
	@echo "installed lib$(LIBNAME) into $(LIBDIR), which the dynamic linker does not search:"
	@echo "  run programs with LD_LIBRARY_PATH=$(LIBDIR), or link them with -Wl,-rpath,$(LIBDIR)"
endif
ifeq ($(DESTDIR),)
	@$(if $(filter $(PKGCONFIGDIR),$(PC_DIRS)),:,echo "pkg-config does not search $(PKGCONFIGDIR): export PKG_CONFIG_PATH=$(PKGCONFIGDIR)")
endif

# The headers and the OpenImageIO module are shared with the other
# precision's library: they stay while its .pc file is installed.
uninstall:
	rm -f $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).a $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).so \
	      $(DESTDIR)$(LIBDIR)/$(SONAME) $(DESTDIR)$(LIBDIR)/lib$(LIBNAME).so.$(VERSION) \
	      $(DESTDIR)$(BINDIR)/$(CLI_INSTALLED) $(DESTDIR)$(PKGCONFIGDIR)/$(LIBNAME).pc
	if [ ! -f $(DESTDIR)$(PKGCONFIGDIR)/$(OTHER_LIBNAME).pc ]; then \
	  rm -f $(DESTDIR)$(INCLUDEDIR)/uvtrace.h $(addprefix $(DESTDIR)$(INCLUDEDIR)/uvtrace/,$(notdir $(wildcard include/uvtrace/*.h))) \
	        $(DESTDIR)$(LIBDIR)/$(MODULE_NAME); \
	  rmdir $(DESTDIR)$(INCLUDEDIR)/uvtrace 2>/dev/null || true; \
	fi

# The Makefile itself: the required flags win over the user's, and `make
# help` names every .PHONY target.
check-make:
	@echo "== the Makefile: required flags after the user's, make help complete"
	@tests/make-check.sh | tee -a build/results.txt

# The source tree's layout: one header per step of the pipeline, no
# duplicated rules, citations that resolve (tests/layout/*.check).
# The BVH's SIMD paths must give the same bits (lib/bvh.h): test_bvh prints
# a digest of hit records for each path it runs (avx2 and sse2 in the default
# build, the first where the CPU has AVX2; portable in the SIMD=portable
# build). Every digest must be the same, over at least two paths.
check-simd:
	@$(MAKE) --no-print-directory REAL=$(REAL) SAN=0 SIMD=auto $(BUILD)/$(REAL)/tests/test_bvh
	@$(MAKE) --no-print-directory REAL=$(REAL) SAN=0 SIMD=portable $(BUILD)/$(REAL)-portable/tests/test_bvh
	@d=$$( { $(BUILD)/$(REAL)/tests/test_bvh && $(BUILD)/$(REAL)-portable/tests/test_bvh; } | \
	       sed -n 's/^hits digest ([a-z]*, \([a-z0-9]*\)): \([0-9a-f]*\) .*/\1 \2/p') || { echo "check-simd: test_bvh failed"; exit 1; }; \
	 echo "== BVH hits, uvt_real = $(REAL):" $$d; \
	 test "$$(printf '%s\n' "$$d" | grep -c .)" -ge 2 && \
	 test "$$(printf '%s\n' "$$d" | awk '{ print $$2 }' | sort -u | grep -c .)" -eq 1

check-layout:
	@echo "== the layout: headers per pipeline step, citations, names"
	@tests/layout/run.sh | tee -a build/results.txt

# Installs into a temporary DESTDIR, builds an example against it through
# pkg-config, runs it, uninstalls, and checks nothing is left behind.
test-install:
	@echo "== install / uninstall into a temporary DESTDIR"
	@SAN=$(SAN) tests/install-test.sh | tee -a build/results.txt

help:
	@echo "make all          build the library, the uvtrace command and the examples (also plain make)"
	@echo "make lib          only the libraries (static, shared) and the OpenImageIO module"
	@echo "make cli          only the uvtrace command"
	@echo "make examples     build the short programs of examples/ into build/double/examples"
	@echo "make run          render examples/scenes/demo.scene to demo.png (demo.ppm without OpenImageIO)"
	@echo "make REAL=float   build everything in single precision (build/float, libuvtrace-float)"
	@echo "make SIMD=portable  the BVH's box and packet tests in plain C99, not SSE2 or AVX2 (build/double-portable)"
	@echo "make test         run every test, in double and float precision; ends with the total"
	@echo "make test SAN=1   the same under AddressSanitizer + UBSan"
	@echo "make test-one     the unit tests of one precision (REAL=double or float)"
	@echo "make test-cli     the command-line tests"
	@echo "make test-preview the preview window's tests (GLFW, under xvfb)"
	@echo "make test-install install both precisions into a temporary DESTDIR, build against them, uninstall"
	@echo "make check-headers  each public header compiles alone, as C99 and as C++"
	@echo "make check-make   the Makefile: required flags after the user's, this list complete"
	@echo "make test-examples  run the programs of examples/, check texture_sample's numbers"
	@echo "make check-layout the source layout: a header per pipeline step, citations resolve, names"
	@echo "make tables       rewrite lib/srgb8_table.h and lib/ewa_table.h from binary128"
	@echo "make check-simd   the BVH's AVX2, SSE2 and portable paths give the same hit bits (test_bvh digests)"
	@echo "make test-valgrind  the command-line tests with uvtrace under valgrind"
	@echo "make test-tsan    the renderer under ThreadSanitizer"
	@echo "make fuzz         libFuzzer on every parser, FUZZ_SECONDS each (default 60; 0 replays the corpus)"
	@echo "make mutate       plant each bug of tests/mutation/ alone; fails if the tests miss one (MUTANTS=names)"
	@echo "make bench        speed against error, beside Embree and OpenImageIO -> BENCHMARKS.md (QUICK=1: under a minute)"
	@echo "make bench-build  only build one precision's benchmark programs (what make bench runs)"
	@echo "make textures     redraw the generated textures (UV grid, checkerboards)"
	@echo "make deps         install OpenImageIO, GLFW and the test tools with apt-get"
	@echo "make install      install into PREFIX=$(PREFIX) (DESTDIR honoured; REAL=float: libuvtrace-float)"
	@echo "make uninstall    remove what make install installed (same PREFIX, DESTDIR, REAL)"
	@echo "make clean        remove build/ and the demo images"
	@echo "make help         this list"

clean:
	rm -rf build uvtrace.pc demo.png demo.ppm

# `make run`: build everything, then render the demo scene. The scene's
# textures are PPMs (textures/ppm/), so it renders in every build; only the
# output format depends on OpenImageIO.
run:
	@$(MAKE) --no-print-directory all
ifeq ($(WITH_OIIO),1)
	$(CLI) render examples/scenes/demo.scene -o demo.png --spp 4
else
	$(CLI) render examples/scenes/demo.scene -o demo.ppm --spp 4
	@echo "wrote demo.ppm; for demo.png install OpenImageIO ('make deps'), then 'make clean run'"
endif

# `make deps`: the Debian/Ubuntu packages for OpenImageIO, the GLFW preview,
# the tests (valgrind, xvfb, clang) and the NASA earth map. Uses sudo unless
# run as root; on other systems prints what to install.
DEPS_APT := build-essential pkg-config libopenimageio-dev openimageio-tools libglfw3-dev \
            libgl1-mesa-dri xvfb xauth valgrind clang xplanet-images libembree-dev python3 parallel \
            shellcheck
deps:
	@if command -v apt-get >/dev/null 2>&1; then \
	  if [ "$$(id -u)" -eq 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  set -x; $$SUDO apt-get update && $$SUDO apt-get install -y $(DEPS_APT); \
	else \
	  echo "apt-get not found; install the equivalents of: $(DEPS_APT)"; \
	  echo "  Fedora: sudo dnf install gcc make pkgconf-pkg-config OpenImageIO-devel OpenImageIO-utils glfw-devel mesa-dri-drivers xorg-x11-server-Xvfb xorg-x11-xauth valgrind clang"; \
	  echo "  macOS:  brew install pkg-config openimageio glfw   (valgrind and Xvfb are not needed there)"; \
	  exit 1; \
	fi

# `make mutate`: the mutation check (tests/mutation/README.md). Each mutant,
# a small realistic bug, is applied alone to a copy of the tree under TMPDIR;
# one of the test programs it names must fail. Not part of `make test`.
# MUTANTS="a b" runs only those.
MUTANTS ?=
.PHONY: mutate check-simd
mutate:
	@tests/mutation/run.sh $(MUTANTS)

# `make fuzz`: the libFuzzer harnesses of tests/fuzz/ (scene, OBJ, PPM/PFM,
# the CLI's option parser), built with clang -fsanitize=fuzzer,address,undefined
# into build/fuzz/, each run for FUZZ_SECONDS on a copy of its seed corpus;
# fails when one crashes. FUZZ_SECONDS=0 only replays the corpus and
# tests/regress/. `make test-tsan`: the renderer under ThreadSanitizer.
FUZZ_SECONDS ?= 60
.PHONY: test-tsan bench-build
fuzz:
	@tests/fuzz/run.sh $(FUZZ_SECONDS)

test-tsan:
	@tests/tsan.sh

# `make bench` (tests/bench/, issue 5): every method's speed and error on the
# same inputs, beside Embree 3 and OpenImageIO's TextureSystem when they are
# installed; writes BENCHMARKS.md, tests/bench/charts/*.svg and
# $(BUILD)/bench/*.csv. `make bench QUICK=1` is the short run CI uses.
QUICK ?= 0
BENCH_B := $(BUILD)/bench/$(REAL)
HAVE_EMBREE := $(shell (pkg-config --exists embree3 2>/dev/null || printf '\#include <embree3/rtcore.h>\n' | $(CC) -E -x c - >/dev/null 2>&1) && echo 1 || echo 0)
ifeq ($(HAVE_EMBREE),1)
  BENCH_PEER_FLAGS += -DBENCH_HAVE_EMBREE=1 $(shell pkg-config --cflags embree3 2>/dev/null)
  BENCH_PEER_LIBS += $(shell pkg-config --libs embree3 2>/dev/null || echo -lembree3)
endif
ifeq ($(HAVE_OIIO),1)
  BENCH_PEER_FLAGS += -DBENCH_HAVE_OIIO=1 $(shell pkg-config --cflags OpenImageIO)
  BENCH_PEER_LIBS += $(shell pkg-config --libs OpenImageIO)
endif
BENCH_BIN := $(BENCH_B)/bench_prim $(BENCH_B)/bench_render $(BENCH_B)/peak $(BENCH_B)/bench_peers \
             $(BENCH_B)/bench_filter $(BENCH_B)/bench_mip $(BENCH_B)/ray_batch $(BENCH_B)/bench_build \
             $(BENCH_B)/bench_threads

bench:
	@$(MAKE) --no-print-directory bench-build REAL=double SAN=0
	@$(MAKE) --no-print-directory bench-build REAL=float SAN=0
	@BENCH_FLAGS='$(CFLAGS) $(REQ_CFLAGS)' CC='$(CC)' CXX='$(CXX)' tests/bench/run.sh $(BUILD) $(QUICK)

bench-build: $(BENCH_BIN)

$(BENCH_B)/common.o: tests/bench/common.c tests/bench/common.h $(HEADERS) $(STAMP) | $(BENCH_B)
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) -c $< -o $@

$(BENCH_B)/bench_prim $(BENCH_B)/bench_render $(BENCH_B)/peak $(BENCH_B)/bench_filter $(BENCH_B)/ray_batch $(BENCH_B)/bench_threads: $(BENCH_B)/%: tests/bench/%.c $(BENCH_B)/common.o $(STATIC)
	$(CC) $(CPPFLAGS) $(PUB_CPPFLAGS) $(CFLAGS) $(REQ_CFLAGS) $(LDFLAGS) $< $(BENCH_B)/common.o -o $@ $(STATIC) $(TEST_LIBS)

$(BENCH_B)/bench_peers: tests/bench/bench_peers.cpp $(BENCH_B)/common.o $(STATIC)
	$(CXX) $(CPPFLAGS) $(PUB_CPPFLAGS) $(BENCH_PEER_FLAGS) $(CXXFLAGS) $(REQ_CXXFLAGS) $(LDFLAGS) $< $(BENCH_B)/common.o -o $@ $(STATIC) $(BENCH_PEER_LIBS) $(LIBS)

# BVH build time beside Embree (issue 15); it reads lib/bvh.h.
$(BENCH_B)/bench_build: tests/bench/bench_build.cpp $(BENCH_B)/common.o $(STATIC) lib/bvh.h
	$(CXX) $(CPPFLAGS) $(PUB_CPPFLAGS) $(BENCH_PEER_FLAGS) $(CXXFLAGS) $(REQ_CXXFLAGS) $(LDFLAGS) $< $(BENCH_B)/common.o -o $@ $(STATIC) $(BENCH_PEER_LIBS) $(LIBS)

# Filtered lookups (issue 9), beside OpenImageIO's TextureSystem when installed.
$(BENCH_B)/bench_mip: tests/bench/bench_mip.cpp $(BENCH_B)/common.o $(STATIC)
	$(CXX) $(CPPFLAGS) $(PUB_CPPFLAGS) $(BENCH_PEER_FLAGS) $(CXXFLAGS) $(REQ_CXXFLAGS) $(LDFLAGS) $< $(BENCH_B)/common.o -o $@ $(STATIC) $(BENCH_PEER_LIBS) $(LIBS)

$(BENCH_B):
	mkdir -p $@
