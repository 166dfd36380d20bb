/* case.h - a case from its files to a discretization ready to step: read and check the
 * inputs, refuse what this version does not implement, build (or read) the Voronoi
 * cells, nodal volumes and masses, the SCNI smoothed gradients, and the stable step.
 * nmap.c, the tests and the benchmarks all go through this. */
#ifndef NM_CASE_H
#define NM_CASE_H

#include "cells.h"
#include "control.h"
#include "material.h"
#include "model.h"
#include "rkshape.h"
#include "smooth.h"
#include "timestep.h"

typedef struct {
    nm_casefiles files;
    nm_control ctl;
    nm_model mdl;
    nm_material *mats;      /* [ctl.nmat] */
    nm_rk rk;
    nm_cells cells;         /* SCNI cells (read from boun.dat/data.id or built) */
    int cells_from_files;   /* 1 when read from the case's boun.dat and data.id */
    nm_smooth sm;
    nm_dtinfo dt;           /* stable step estimate */
    int have_control, have_model, have_cells, have_smooth;
} nm_case;

typedef struct {
    int want_rcond;         /* condition statistics (for --check) */
    int force_voronoi;      /* build cells even when boun.dat/data.id exist */
    int integration;        /* LSEMI = 1: NM_INTEG_* of semilag.h (0: the default) */
    int stabilize;          /* LSEMI = 1: NM_STAB_* (0: the default), for the initial stable step */
    double stab_coef;       /* its coefficient (0: the default 1) */
} nm_case_options;

/* Read and check every input of the case in dir; refuse unimplemented options.  On
 * failure what was read is freed (nm_case_free afterwards is harmless). */
int nm_case_load(const char *dir, nm_case *cs);
/* Cells, volumes, masses, shape functions and the stable step.  LSEMI = 1: no cells;
 * volumes from XVOL.dat and the SNNI operator of the initial configuration. */
int nm_case_discretize(nm_case *cs, const nm_case_options *opt);
void nm_case_free(nm_case *cs);

/* Options of the control file this version does not implement: NM_OK, or NM_ERR
 * naming the first one found and its card. */
int nm_case_refuse_unsupported(const nm_control *c);

#endif
