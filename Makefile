# NMAP-C build.  `make` builds ./nmap; `make test` builds and runs every test and ends
# with "N passed, N failed"; `make sanitize` runs the same tests under ASan + UBSan;
# `make run` runs the wave bar; `make bench` prints node-steps per second; `make verify`
# runs `nmap verify --quick`; `make plots` draws the work-precision diagrams of
# docs/figures/ from the `nmap verify --full` results in $(VERIFY_FULL) (running it first
# when they are missing: about an hour).
# CC and CFLAGS may be given on the command line.  DETFLAGS keeps results bit-identical
# across compilers (no FMA contraction); it is added to every compile.

# `make MPI=1 ...` builds the optional MPI version with mpicc into build-mpi/ (binary
# build-mpi/nmap): NM_USE_MPI is seen by src/parallel.c alone.  Without it, no MPI anywhere.
MPI     ?= 0
ifeq ($(MPI),1)
CC       = mpicc
BUILD   ?= build-mpi
NMAP    ?= build-mpi/nmap
MPIFLAGS = -DNM_USE_MPI
endif
CC      ?= cc
CFLAGS  ?= -std=c99 -pedantic -Wall -Wextra -O3
DETFLAGS = -ffp-contract=off $(MPIFLAGS)
LDLIBS   = -lm
BUILD   ?= build
NMAP    ?= ./nmap

SRC      = $(sort $(wildcard src/*.c src/materials/*.c))
HDR      = $(wildcard src/*.h src/materials/*.h)
OBJ      = $(SRC:src/%.c=$(BUILD)/%.o)
TSRC     = $(sort $(wildcard tests/test_*.c))
TOBJ     = $(TSRC:tests/%.c=$(BUILD)/%.o)
LIB      = $(BUILD)/libnmap.a

.PHONY: all test sanitize run bench check-vtk verify plots clean test-mpi
all: $(NMAP)

$(BUILD)/%.o: src/%.c $(HDR) | $(BUILD)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(DETFLAGS) -Isrc -c $< -o $@

$(LIB): $(OBJ)
	rm -f $@
	ar rcs $@ $(OBJ)

$(NMAP): nmap.c $(LIB)
	$(CC) $(CFLAGS) $(DETFLAGS) -Isrc nmap.c $(LIB) $(LDLIBS) -o $@

$(BUILD):
	mkdir -p $(BUILD)

# The test registry is generated from the NM_TEST(name) lines of tests/test_*.c.
$(BUILD)/tests.inc: $(TSRC) | $(BUILD)
	sed -n 's/^NM_TEST(\([A-Za-z0-9_]*\)).*/NM_TEST_ENTRY(\1)/p' $(TSRC) > $@

$(BUILD)/test_%.o: tests/test_%.c tests/harness.h $(HDR) | $(BUILD)
	$(CC) $(CFLAGS) $(DETFLAGS) -Isrc -Itests -c $< -o $@

$(BUILD)/nmap_tests: tests/main.c $(BUILD)/tests.inc $(TOBJ) $(LIB)
	$(CC) $(CFLAGS) $(DETFLAGS) -Isrc -Itests -I$(BUILD) tests/main.c $(TOBJ) $(LIB) $(LDLIBS) -o $@

# `make test` runs each test as its own process, TEST_JOBS at a time (tests/parallel.sh;
# TEST_JOBS=1 runs them one after the other); `build/nmap_tests [FILTER]` runs them in one
# process.  `make sanitize` sets NMAP_TEST_LIGHT=1: the heaviest tests run their cases at
# a smaller size (fewer particles or steps), same tolerances, every assertion
# (tests/harness.h nm_test_light).
TEST_JOBS ?= 2
test: $(NMAP) $(BUILD)/nmap_tests
	sh tests/parallel.sh $(BUILD)/nmap_tests $(NMAP) build/test-tmp $(TEST_JOBS)

SANFLAGS = -std=c99 -pedantic -Wall -Wextra -O1 -g -fno-omit-frame-pointer \
           -fsanitize=address,undefined -fno-sanitize-recover=undefined
sanitize:
	NMAP_TEST_LIGHT=1 $(MAKE) BUILD=build-san NMAP=build-san/nmap CFLAGS="$(SANFLAGS)" test

run: $(NMAP)
	$(NMAP) prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o $(BUILD)/cases/wave_bar
	$(NMAP) --verify=wavebar $(BUILD)/cases/wave_bar

verify: $(NMAP)
	$(NMAP) verify --quick -o $(BUILD)/verify-quick

# PLOT_CSV: the results the diagrams are drawn from; the committed figures are drawn from
# docs/figures/verify_full.csv (`make plots PLOT_CSV=docs/figures/verify_full.csv`; what
# it holds and which runs made it: VALIDATION.md 5b).
VERIFY_FULL ?= $(BUILD)/verify-full
PLOT_CSV ?= $(VERIFY_FULL)/results.csv
plots: $(NMAP)
	test -f $(PLOT_CSV) || nice $(NMAP) verify --full -o $(VERIFY_FULL)
	mkdir -p docs/figures
	$(NMAP) plot $(PLOT_CSV) --plot wavebar -o docs/figures/wavebar.svg \
	    --title "Wave bar: free-end displacement error against run time (t = 1e-4 s)" \
	    --ylabel "relative L2 error of u(t) at the free end"
	$(NMAP) plot $(PLOT_CSV) --plot taylor_height -o docs/figures/taylor_height.svg \
	    --title "Taylor bar: final height error against run time" --ylabel "|H / 1.651 cm - 1|"
	$(NMAP) plot $(PLOT_CSV) --plot taylor_radius -o docs/figures/taylor_radius.svg \
	    --title "Taylor bar: impact-face radius error against run time" --ylabel "|R / 0.835 cm - 1|"

bench: $(NMAP)
	sh bench/run.sh $(NMAP)

# The MPI build against the serial one, byte for byte, on 1, 2 and 3 ranks (tests/mpi/run.sh;
# says "skipped" and succeeds when mpicc or mpirun is missing).
test-mpi: $(NMAP)
	sh tests/mpi/run.sh $(NMAP)

# Needs python3-vtk9 (installed by .ci/run): ParaView's own reader opens our .vtu/.pvd.
check-vtk: $(NMAP)
	sh tests/check_vtk.sh $(NMAP)
	$(NMAP) prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o $(BUILD)/cases/vtkbar
	$(NMAP) --quiet --max-steps 3000 $(BUILD)/cases/vtkbar > /dev/null
	sh tests/check_vtk.sh $(BUILD)/cases/vtkbar/out

clean:
	rm -rf build build-san build-O0 build-fuzz build-mpi nmap

# Fuzzing (not part of `make test`): `make fuzz-build` builds the afl++ harness
# build-fuzz/fuzz_reader (afl-cc with ASan+UBSan); `make fuzz READER=gmsh SECONDS=600`
# runs one afl-fuzz instance on one reader (see tests/fuzz/README.md).
AFLCC    ?= afl-cc
READER   ?= gmsh
SECONDS  ?= 600
.PHONY: fuzz-build fuzz
fuzz-build:
	$(MAKE) BUILD=build-fuzz CC=$(AFLCC) CFLAGS="-std=c99 -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined" build-fuzz/libnmap.a
	AFL_USE_ASAN=0 $(AFLCC) -std=c99 -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined -Isrc tests/fuzz/fuzz_reader.c build-fuzz/libnmap.a -lm -o build-fuzz/fuzz_reader
fuzz: fuzz-build
	sh tests/fuzz/run.sh $(READER) $(SECONDS)
