/* fuzz_reader.c - afl++ harness for NMAP-C's readers (not part of `make test`).
 *
 *   fuzz_reader KIND FILE
 *
 * KIND: gmsh, shape, patran (prepro meshes), control (NMAP_Input.dat), coor, id, bound,
 * nforce, initial, dila, xvol (one model file of the case, replaced
 * by FILE), cells (FILE as data.id with the case's boun.dat).  Model files replace
 * those of tests/data/manual/bar20 (the manual's 20-node bar).  The reader runs once;
 * any exit other than a crash or a sanitizer report is a pass.  Errors must be
 * messages: the harness prints the message so a seed's effect can be inspected. */
#include <stdio.h>
#include <string.h>
#include "cells.h"
#include "control.h"
#include "error.h"
#include "model.h"
#include "prepro_mesh.h"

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
    } else {
        rc = model_one(kind, file);
    }
    if (rc != NM_OK) printf("%s\n", nm_errmsg());
    return rc == NM_OK ? 0 : 1;
}
