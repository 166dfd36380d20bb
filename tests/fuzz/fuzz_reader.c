/* fuzz_reader.c - afl++ harness for NMAP-C's readers (not part of `make test`).
 *
 *   fuzz_reader KIND FILE
 *
 * KIND: gmsh, shape, patran (prepro meshes), control (NMAP_Input.dat), coor, id, bound,
 * nforce, initial, dila, xvol (one model file of the case, replaced
 * by FILE), cells (FILE as data.id with the case's boun.dat), restart (FILE as a restart
 * file of the case, read into its solver; the harness first rewrites the checksum so
 * that the fuzzer gets past it to the fields: the checksum test itself is in
 * tests/test_restart.c).  Model files replace those of tests/data/manual/bar20 (the
 * manual's 20-node bar); the restart kind reads the case $NMAP_FUZZ_CASE (run.sh makes
 * J2 variants of bar20, Lagrangian or semi-Lagrangian, so the history arrays and the
 * semi-Lagrangian state are in the file) or bar20.  The reader runs once;
 * any exit other than a crash or a sanitizer report is a pass.  Errors must be
 * messages: the harness prints the message so a seed's effect can be inspected. */
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include "case.h"
#include "cells.h"
#include "control.h"
#include "error.h"
#include "model.h"
#include "prepro_mesh.h"
#include "restart.h"
#include "run.h"
#include "semilag.h"

#define CASE_DIR "tests/data/manual/bar20"

static int model_one(const char *kind, const char *file)
{
    nm_casefiles f;
    nm_control c;
    nm_model m;
    int rc;
    if (nm_case_locate(CASE_DIR, &f) != NM_OK) return 2;
    if (nm_control_read(f.control, &c) != NM_OK) return 2;
    if (strcmp(kind, "coor") == 0) snprintf(f.coor, sizeof f.coor, "%s", file);
    else if (strcmp(kind, "id") == 0) snprintf(f.id, sizeof f.id, "%s", file);
    else if (strcmp(kind, "bound") == 0) snprintf(f.bound, sizeof f.bound, "%s", file);
    else if (strcmp(kind, "nforce") == 0) snprintf(f.nforce, sizeof f.nforce, "%s", file);
    else if (strcmp(kind, "initial") == 0) snprintf(f.initial, sizeof f.initial, "%s", file);
    else if (strcmp(kind, "dila") == 0) snprintf(f.dila, sizeof f.dila, "%s", file);
    else if (strcmp(kind, "xvol") == 0) snprintf(f.xvol, sizeof f.xvol, "%s", file);
    else { nm_control_free(&c); return 2; }
    rc = nm_model_read(&f, &c, &m);
    if (rc == NM_OK) nm_model_free(&m);
    nm_control_free(&c);
    return rc;
}

/* FILE with its checksum (FNV-1a 64 of the bytes before the 16-byte trailer) made
 * right, written to out; 0 on success. */
static int fix_checksum(const char *file, const char *out)
{
    FILE *f = fopen(file, "rb");
    unsigned char *b;
    long len;
    if (!f) return -1;
    fseek(f, 0, SEEK_END);
    len = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = malloc(len > 0 ? (size_t)len : 1);
    if (!b || (len > 0 && fread(b, 1, (size_t)len, f) != (size_t)len)) { fclose(f); free(b); return -1; }
    fclose(f);
    if (len >= 16) {
        unsigned long long h = 0xcbf29ce484222325ULL;
        long k;
        for (k = 0; k < len - 16; k++) {
            h ^= b[k];
            h *= 0x100000001b3ULL;
        }
        memcpy(b + len - 16, &h, sizeof h);
    }
    f = fopen(out, "wb");
    if (!f) { free(b); return -1; }
    if (len > 0) fwrite(b, 1, (size_t)len, f);
    fclose(f);
    free(b);
    return 0;
}

/* The restart reader on FILE, for the case nmap would run with its default options.
 * The case is loaded and the solver set up before afl's fork server starts (deferred
 * initialization, __AFL_INIT): each input then costs only the read. */
static int restart_one(const char *file)
{
    const char *dir = getenv("NMAP_FUZZ_CASE");
    nm_case cs;
    nm_case_options co = {0, 0, 0, 0, 0.0};
    nm_run_options ro;
    nm_restart_key key;
    nm_restart_run run;
    nm_solver s;
    nm_semilag_options slo;
    char fixed[1200];
    int rc;
    if (!dir || !*dir) dir = CASE_DIR;
    if (nm_case_load(dir, &cs) != NM_OK || nm_case_discretize(&cs, &co) != NM_OK) return 2;
    memset(&ro, 0, sizeof ro);
    ro.vtk = 1;
    ro.bc_mode = NM_BC_COEFFICIENT;
    ro.dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
    if (nm_run_restart_key(&cs, &ro, &key) != NM_OK) { nm_case_free(&cs); return 2; }
    memset(&slo, 0, sizeof slo);   /* as nm_run sets them up (run.c) */
    slo.dt_safety = nm_dt_safety(0.0, cs.ctl.lsemi, nm_dt_full_safety(&cs.mdl, 0, 0));
    slo.dt_crit0 = cs.dt.dt_crit;
    if (nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, ro.dt, ro.bc_mode, &slo) != NM_OK) {
        nm_case_free(&cs);
        return 2;
    }
#ifdef __AFL_HAVE_MANUAL_CONTROL
    __AFL_INIT();
#endif
    snprintf(fixed, sizeof fixed, "%s.fixed", file);
    if (fix_checksum(file, fixed) != 0) rc = 2;
    else rc = nm_restart_read(fixed, &key, &s, &run);
    if (rc == NM_OK) nm_restart_run_free(&run);
    remove(fixed);
    nm_solver_free(&s);
    nm_case_free(&cs);
    return rc;
}

int main(int argc, char **argv)
{
    const char *kind, *file;
    int rc;
    nm_set_quiet(1);
    if (argc != 3) {
        fprintf(stderr, "usage: fuzz_reader KIND FILE\n");
        return 2;
    }
    kind = argv[1];
    file = argv[2];
#ifdef __AFL_HAVE_MANUAL_CONTROL
    /* the restart kind defers the fork server past its case set-up (restart_one); a binary
     * with a deferred fork server must start it itself, so every other kind starts it here
     * (without this line afl-fuzz fails its handshake on every other reader) */
    if (strcmp(kind, "restart") != 0) __AFL_INIT();
#endif
    if (strcmp(kind, "gmsh") == 0 || strcmp(kind, "shape") == 0 || strcmp(kind, "patran") == 0) {
        nm_mesh m;
        rc = strcmp(kind, "gmsh") == 0 ? nm_gmsh_read(file, &m)
           : strcmp(kind, "shape") == 0 ? nm_shape_read(file, &m) : nm_patran_read(file, &m);
        if (rc == NM_OK) nm_mesh_free(&m);
    } else if (strcmp(kind, "control") == 0) {
        nm_control c;
        rc = nm_control_read(file, &c);
        if (rc == NM_OK) nm_control_free(&c);
    } else if (strcmp(kind, "cells") == 0) {
        nm_casefiles f;
        nm_control c;
        nm_model m;
        nm_cells cl;
        if (nm_case_locate(CASE_DIR, &f) != NM_OK || nm_control_read(f.control, &c) != NM_OK) return 2;
        if (nm_model_read(&f, &c, &m) != NM_OK) return 2;
        rc = nm_cells_read(f.boun, file, m.n, m.voronoi_nvert, m.voronoi_nvface, &cl);
        if (rc == NM_OK) nm_cells_free(&cl);
        nm_model_free(&m);
        nm_control_free(&c);
    } else if (strcmp(kind, "restart") == 0) {
        rc = restart_one(file);
    } else {
        rc = model_one(kind, file);
    }
    if (rc != NM_OK) printf("%s\n", nm_errmsg());
    return rc == NM_OK ? 0 : 1;
}
