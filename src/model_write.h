/* model_write.h - writers of NMAP's model files (manual chapter 2, Figs 21-26): the
 * node-wise material/body/initial-condition assignment from NMAP_Input.dat's groups, and
 * the files input_coor.dat, input_dila.dat, input_id.dat, input_initial.dat,
 * input_bound.dat, input_nforce.dat, XVOL.dat, input_fem.dat (plus boun.dat and data.id
 * through cells.h when LSEMI = 0).
 *
 * Numbers are written in the manual's Fortran E style with 17 significant digits, enough
 * to read back the same double: 0.10020000000000000E-01.  Node numbers are 1-based.
 */
#ifndef NM_MODEL_WRITE_H
#define NM_MODEL_WRITE_H

#include <stddef.h>
#include "control.h"
#include "prepro_mesh.h"

/* Format v as [-]0.DDDDDDDDDDDDDDDDDE+XX (17 digits; the shortest digits that read back
 * exactly, padded with zeros).  Returns buf, or NULL when v is not finite. */
char *nm_fmt_e(char *buf, size_t cap, double v);

/* What NMAP_Input.dat's groups give each node. */
typedef struct {
    int n;
    int *mat;        /* [n] material set id (as written in MAT_ID) */
    int *body;       /* [n] body set id (BODY_ID) */
    int *bodyidx;    /* [n] index into c->body (the Voronoi cells' body number) */
    int *has_idis;   /* [n] */
    double *idis;    /* [3n] */
    int *has_vel;    /* [n] */
    double *vel;     /* [3n] */
    int nidis, nvel; /* nodes with an initial displacement / velocity */
} nm_assign;

/* Every node must be in exactly one material set and one body set; a node in two initial
 * displacement (or velocity) sets must get the same values from both; groups must name
 * nodes of the model.  Errors name NMAP_Input.dat and the line of the set. */
int nm_assign_from_control(int n, const nm_control *c, nm_assign *a);
void nm_assign_free(nm_assign *a);

int nm_write_coor(const char *path, const nm_mesh *m, int nvert, int nvface);
int nm_write_dila(const char *path, const nm_mesh *m);
int nm_write_id(const char *path, const nm_assign *a);
int nm_write_initial(const char *path, const nm_assign *a);
int nm_write_bound(const char *path, const nm_mesh *m);
int nm_write_nforce(const char *path, const nm_mesh *m);
int nm_write_xvol(const char *path, const nm_mesh *m);
/* input_fem.dat (NMAP-C's format, docs/notes/prepro.md): "NELEM NPER", then one line per
 * element "e n1 ... nNPER" (1-based); "0 0" when the model has no elements. */
int nm_write_fem(const char *path, const nm_mesh *m);

typedef struct {
    int nnode, nelem;
    double volume;        /* sum of nodal volumes */
    int scni;             /* boun.dat and data.id written */
    double cell_volume;   /* total Voronoi cell volume (SCNI) */
    int nvert, nvface;    /* input_coor.dat's last line */
    int nfixed, nprescribed, nforced, nidis, nvel;
    int xvol;             /* XVOL.dat written */
} nm_case_summary;

/* Assign, then write every model file into dir (which must exist).  m must have volumes
 * and support sizes.  SCNI (LSEMI = 0): boun.dat and data.id from nm_voronoi_build;
 * SNNI (LSEMI = 1): XVOL.dat.  A stale file of the other scheme left in dir by an earlier
 * run (XVOL.dat, or boun.dat and data.id) is removed. */
int nm_write_case(const nm_mesh *m, const nm_control *c, const char *dir, nm_case_summary *s);

#endif
