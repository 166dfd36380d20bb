/* model.h - the discretized model: particles in struct-of-arrays form.
 *
 * Filled by input_model.c from the files of chapter 2 (input_coor.dat, input_dila.dat,
 * input_id.dat, input_initial.dat, input_bound.dat, input_nforce.dat, XVOL.dat) and the
 * control data.  Node i (0-based here) is node i+1 of the files.  Vectors are stored
 * interleaved per node (x[3*i+d]); symmetric tensors in Voigt order xx yy zz xy yz xz,
 * the manual's output order.  Units are whatever consistent set the case uses.
 */
#ifndef NM_MODEL_H
#define NM_MODEL_H

#include "control.h"

/* Degree-of-freedom codes (input_bound.dat: positive = free, 0 = fixed, negative =
 * prescribed non-zero total displacement). */
enum { NM_DOF_FREE = 0, NM_DOF_FIXED = 1, NM_DOF_PRESCRIBED = 2 };

typedef struct {
    int n;              /* number of nodes */
    double *X;          /* [3n] initial coordinates (input_coor.dat) */
    double *dila;       /* [3n] support sizes as read (input_dila.dat or DCJP), unscaled */
    double *a;          /* [3n] kernel support half-widths used by the solver (length):
                           a = nm_support_factor(degree) * body scale * dila; for a
                           spherical kernel all three hold the radius (see kernel.h) */
    int *mat;           /* [n] material set index into control.mat (0-based) */
    int *body;          /* [n] body set index into control.body (0-based) */
    double *vol;        /* [n] nodal volume (XVOL.dat or the Voronoi cell), 0 until known */
    double *mass;       /* [n] lumped mass rho * vol, 0 until known */
    int *dof;           /* [3n] NM_DOF_* per degree of freedom */
    double *ubar;       /* [3n] prescribed total displacement (unscaled by DCURVE) */
    double *fnode;      /* [3n] prescribed nodal force (unscaled by FCURVE) */
    double *u0;         /* [3n] initial displacement */
    double *v0;         /* [3n] initial velocity */
    int nprescribed;    /* number of nodes with a prescribed non-zero displacement */
    int nforced;        /* number of nodes with a prescribed force */
    int has_xvol;       /* XVOL.dat was read */
    int voronoi_nvert;  /* last line of input_coor.dat: number of Voronoi vertices */
    int voronoi_nvface; /*   ... and vertices per face; 0 0 when no Voronoi data */
} nm_model;

/* File names of a case, found case-insensitively in the case directory. */
typedef struct {
    char dir[1024];
    char control[1200];  /* NMAP_Input.dat */
    char coor[1200];     /* input_coor.dat */
    char dila[1200];     /* input_dila.dat */
    char id[1200];       /* input_id.dat */
    char initial[1200];  /* input_initial.dat */
    char bound[1200];    /* input_bound.dat */
    char nforce[1200];   /* input_nforce.dat */
    char xvol[1200];     /* XVOL.dat (SNNI only; "" if absent) */
    char boun[1200];     /* boun.dat (SCNI only; "" if absent) */
    char dataid[1200];   /* data.id (SCNI only; "" if absent) */
} nm_casefiles;

/* Locate the case's files (names matched case-insensitively, as the manual writes
 * both input_coor.dat and Input_coor.dat).  A required file that is missing is an
 * error naming it and the directory. */
int nm_case_locate(const char *dir, nm_casefiles *f);

/* Read every model file and check it against the control data: node counts agree,
 * node numbers in range and in sequence, ids match the control file's groups, etc.
 * Computes m->a from the support sizes (needs the kernel: see kernel.h). */
int nm_model_read(const nm_casefiles *f, const nm_control *c, nm_model *m);
void nm_model_free(nm_model *m);

/* Compute m->a from m->dila, the body scale factors and the kernel type. */
void nm_model_support(nm_model *m, const nm_control *c);

#endif
