/* control.h - the contents of NMAP_Input.dat (manual chapter 3), card by card.
 *
 * The reader (input_control.c) fills this struct and checks each value against the
 * manual's range; semantic checks that need the model (node numbers in range, groups
 * consistent with input_id.dat) are done in input_model.c.
 * Ids (group, body, material set) are kept as the user wrote them; the arrays are in
 * file order.  Node numbers are 1-based as in the files.
 */
#ifndef NM_CONTROL_H
#define NM_CONTROL_H

#define NM_MAX_MAT_PARAMS 27   /* AFC models (Table 4) have the most */

/* Material set types (MAT_ID second column, manual ch. 3). */
enum { NM_MAT_ELASTIC = 1, NM_MAT_DRUCKER_PRAGER = 2, NM_MAT_J2 = 3,
       NM_MAT_AFC_MACRO = 4, NM_MAT_AFC_MULTI = 5 };

typedef struct {
    int id;            /* Group ID */
    int type;          /* 1: Node_Beg..Node_End step Node_Inc; 2: explicit list */
    int nnode;         /* number of nodes in the group */
    int *node;         /* [nnode] 1-based node numbers, in the order given */
    int line;          /* line of the group's definition in NMAP_Input.dat */
} nm_group;

typedef struct {
    int id;            /* body Set ID */
    int group;         /* Node Group id */
    double scale;      /* SCALING FACTOR FOR DCJP (support-size factor) */
    double fric;       /* FRIC_COEFF (default 0 with a warning when omitted) */
    int line;
} nm_bodyset;

typedef struct {
    int id;            /* material Set ID */
    int type;          /* NM_MAT_* */
    int group;         /* Node Group id */
    int nparam;        /* parameter count of the type (Tables 1-4) */
    double param[NM_MAX_MAT_PARAMS];   /* in the order of Tables 1-4 */
    int line;          /* line of the MAT_ID entry */
    int param_line;    /* first line of the parameter list */
} nm_matset;

typedef struct {
    int id;            /* set ID */
    int group;         /* Node Group id */
    double value[3];   /* DISPI(1:3) or VELI(1:3) */
    int line;
} nm_icset;

typedef struct {
    char path[1024];   /* file the control data came from */

    /* * RKPM Parameter */
    int norder;        /* NORDER: 0 constant, 1 linear, 2 quadratic basis */
    int ispline;       /* ISPLINE 1..10: B-spline degree 1..5, rectangular (1-5) or spherical (6-10) */
    int idila;         /* IDILA: 0 uniform DCJP, 1 per-node input_dila.dat */
    char cmesh;        /* CMESH: 'H' or 'T' */
    double dcjp[3];    /* DCJP(1:3) support size used when IDILA = 0 */

    /* * Logical Parameters */
    int lsemi;         /* LSEMI: 0 Lagrangian/SCNI, 1 semi-Lagrangian/SNNI */
    int lfemrk;        /* LFEMRK: FEM-RKPM coupling */
    int lgrav;         /* LGRAV: gravity on */
    int lsupadj;       /* LSUPADJ: automatic support adjustment */
    int lnew;          /* LNEW: 1 new job, 0 restart */
    int lbinary;       /* LBINARY: 0 ASCII, 1 binary output */
    int icontact;      /* ICONTACT: 0 none (default when omitted), 1, 2, 3 */
    int iboxsw;        /* IBOXSW: steps between neighbour searches (LSEMI = 1) */

    /* * Output Control */
    int ioutfreq;      /* IOUTFREQ: steps between outputs */
    int idisp, isigep, iecho, isupp, imass;
    int iforce;        /* IFORCE: unused, default 0 */
    int iinterout;     /* IINTEROUT: steps between restart files, default 0 (none) */
    int logical_line;  /* lines of the LSEMI ... LNEW record, the IOUTFREQ ... IINTEROUT */
    int output_line;   /*   record and the TIMS record, for messages */
    int tims_line;

    /* * Node Group Definition */
    int ngroup;
    nm_group *group;

    /* * Body Set */
    int nbody;
    nm_bodyset *body;

    /* * Material Set */
    int nmat;
    nm_matset *mat;

    /* * Time Integration */
    double tims[3];    /* TIMS: begin, end, increment */
    double gamma;      /* GAMMA (Newmark, beta = 0) */
    double fcurve[2];  /* FCURVE: force scale = FCURVE(2) - FCURVE(1) */
    double dcurve[2];  /* DCURVE: displacement scale = DCURVE(2) - DCURVE(1) */
    double gdir[3];    /* G_DIR: gravity; body force F = -m * G_DIR */

    /* * Initial Displacement / * Initial Velocity */
    int nidis;
    nm_icset *idis;
    int nvel;
    nm_icset *vel;
} nm_control;

/* Parameter count of a material type (Tables 1-4), 0 for an unknown type; its name
 * ("unknown"); the name of its parameter k ("?").  From the model classes' own tables
 * (material.c). */
int nm_material_param_count(int type);
const char *nm_material_type_name(int type);
const char *nm_material_param_name(int type, int k);

/* Read and check NMAP_Input.dat.  On error returns NM_ERR with a message naming the
 * file, the line, the card, what was expected and what was found. */
int nm_control_read(const char *path, nm_control *c);
void nm_control_free(nm_control *c);

/* NM_OK when the span TIMS(2) - TIMS(1) at the step dt takes fewer than INT_MAX steps;
 * else NM_ERR naming the file, the TIMS line and the card. */
int nm_control_check_steps(const nm_control *c, double dt);

/* Find a group/body/material by id; NULL when absent. */
const nm_group *nm_control_group(const nm_control *c, int id);

#endif
