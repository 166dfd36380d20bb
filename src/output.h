/* output.h - result files: the manual's DISP_xxx.OUT, SIGEP_xxx.OUT, NodalMass.OUT,
 * SupportSize.OUT and NMAP_Model.OUT (output_nmap.c), and VTK XML .vtu files with a .pvd
 * time collection for ParaView (output_vtk.c).  The writers take plain arrays (no solver
 * state), so a test can call them with made-up fields. */
#ifndef NM_OUTPUT_H
#define NM_OUTPUT_H

#include <stdio.h>
#include "control.h"
#include "model.h"

/* The nodal fields written at an output step.  Arrays hold n or 3n or 6n doubles;
 * optional ones may be NULL (written as zeros). */
typedef struct {
    int n;
    int step;             /* time-step number (the xxx of DISP_xxx.OUT) */
    double time;          /* physical time */
    const double *x;      /* [3n] current coordinates */
    const double *u;      /* [3n] displacement */
    const double *v;      /* [3n] velocity */
    const double *sig;    /* [6n] Cauchy stress, Voigt xx yy zz xy yz xz */
    const double *eps;    /* [6n] total strain, same order (tensor shear components) */
    const double *eps_p;  /* [n] effective plastic strain or NULL */
    const double *dmg_s;  /* [n] shear damage (DISP column 5) or NULL */
    const double *dmg_t;  /* [n] tension damage (DISP column 10) or NULL */
    const int *body;      /* [n] body set id (as in the control file) */
    const int *mat;       /* [n] material set id */
    int idid;             /* 3 RKPM, 2 FEM-RKPM coupling (DISP column 6) */
} nm_fields;

/* DISP_xxx.OUT (xxx = step, at least 3 digits) in dir; binary when lbinary = 1
 * (layout in docs/decisions.md). */
int nm_write_disp(const char *dir, const nm_fields *f, int lbinary);
/* SIGEP_xxx.OUT; column 14 is the von Mises stress. */
int nm_write_sigep(const char *dir, const nm_fields *f, int lbinary);
/* NodalMass.OUT: one mass per line, node order. */
int nm_write_nodal_mass(const char *dir, int n, const double *mass);
/* SupportSize.OUT: the scaled support sizes, 3 columns (x y z) per node. */
int nm_write_support_size(const char *dir, int n, const double *size3);
/* NMAP_Model.OUT: echo of the control data and a summary of the model files. */
int nm_write_model_echo(const char *dir, const nm_control *c, const nm_model *m);

/* Output directory (output_dir.c): create dir and remove the result files an earlier
 * run left in it (DISP_*.OUT, SIGEP_*.OUT, NodalMass.OUT, SupportSize.OUT,
 * NMAP_Model.OUT, history.csv, nmap_*.vtu, nmap.pvd, wavebar_history.csv and their
 * .tmp), printing one note on log when any was removed.  Nothing else is touched.
 * Every result file is written under NAME.tmp and renamed when complete, never through
 * a symbolic link (platform.h nm_out_open / nm_out_commit). */
int nm_output_prepare_dir(const char *dir, FILE *log);
/* 1 when name is one of the result-file names above. */
int nm_output_is_result_name(const char *name);

/* von Mises equivalent stress of a Voigt stress. */
double nm_von_mises(const double s[6]);

/* VTK: one <prefix>_NNNNNN.vtu per call (appended raw binary, UInt64 headers, one
 * VERTEX cell per particle) and the collection <prefix>.pvd rewritten to list every
 * file so far with timestep = physical time.  Point data: displacement, velocity,
 * stress, strain, von_mises, eps_p, damage, damage_tension, body, material. */
typedef struct {
    char dir[1024];
    char prefix[256];
    int nfiles;
    int cap;
    double *times;
    int *steps;
} nm_vtk_series;

void nm_vtk_series_init(nm_vtk_series *s, const char *dir, const char *prefix);
int nm_vtk_write_step(nm_vtk_series *s, const nm_fields *f);
void nm_vtk_series_free(nm_vtk_series *s);

#endif
