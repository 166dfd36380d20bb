/* prepro_mesh.h - the preprocessor's in-memory model: nodes, HEX8 or TET4 elements,
 * boundary conditions taken from the mesh, nodal volumes and support sizes.
 *
 * Readers (prepro_shapes.c, prepro_patran.c, prepro_gmsh.c) collect nodes, elements and
 * boundary requests under the file's own node ids into an nm_rawmesh; nm_rawmesh_build
 * checks and renumbers them into an nm_mesh (nodes 0..n-1 here, 1..n in the files).
 * Rules (docs/notes/prepro.md):
 *   - node volume = sum over the elements touching the node of (element volume / nodes
 *     per element), so the volumes sum to the mesh volume; lattice shapes without
 *     elements give their cell volumes directly;
 *   - IDILA = 1 support size per direction = NM_PREPRO_SIZE_FACTOR (0.501) times the
 *     largest extent (bounding box, per direction) of the elements touching the node, or
 *     times the lattice spacing for built-in shapes; IDILA = 0: DCJP.
 */
#ifndef NM_PREPRO_MESH_H
#define NM_PREPRO_MESH_H

#include "control.h"

#define NM_PREPRO_SIZE_FACTOR 0.501

enum { NM_ELEM_NONE = 0, NM_ELEM_TET4 = 4, NM_ELEM_HEX8 = 8 };

/* A named range of the final node numbering, for the summary the CLI prints
 * (one per built-in shape, one per Gmsh physical volume). */
typedef struct {
    char name[80];
    int first;          /* 0-based first node */
    int count;
} nm_mesh_range;

typedef struct {
    int n;              /* nodes */
    double *X;          /* [3n] coordinates */
    double *h;          /* [3n] lattice spacing of built-in shape nodes; 0 for mesh nodes */
    double *vol;        /* [n] nodal volume (filled by nm_mesh_volumes; preset for
                           lattice nodes that no element touches) */
    int *vol_preset;    /* [n] 1 when vol[] was given by a shape */
    double *dila;       /* [3n] support sizes (nm_mesh_support) */
    int *dof;           /* [3n] NM_DOF_* of model.h */
    double *ubar;       /* [3n] prescribed total displacement */
    double *fnode;      /* [3n] nodal force */
    int *has_force;     /* [n] */
    long *file_id;      /* [n] the node's id in the mesh file (for messages) */
    int kind;           /* NM_ELEM_*: the one element type of the model */
    int nper;           /* nodes per element (4 or 8), 0 without elements */
    int nelem;
    int *conn;          /* [nelem*nper] 0-based node numbers */
    double *evol;       /* [nelem] element volumes */
    int nrange;
    nm_mesh_range *range;
    char source[1024];  /* the mesh file */
    int ncap, ecap, rcap;
} nm_mesh;

void nm_mesh_init(nm_mesh *m);
void nm_mesh_free(nm_mesh *m);
int nm_mesh_add_node(nm_mesh *m, double x, double y, double z);   /* returns index */
void nm_mesh_add_range(nm_mesh *m, const char *name, int first, int count);

/* Prescribe dof comp (0..2) of node i: value 0 fixes it, non-zero prescribes a total
 * displacement.  The same dof given two different values is an error at file:line. */
int nm_mesh_set_disp(nm_mesh *m, int i, int comp, double value, const char *file, int line);
void nm_mesh_add_force(nm_mesh *m, int i, int comp, double value);

/* Element volumes (HEX8: faces split at their centroids, so neighbouring elements tile
 * exactly; TET4: the determinant) and nodal volumes.  A degenerate element is an error. */
int nm_mesh_volumes(nm_mesh *m);
/* Support sizes: DCJP when c->idila == 0, else the rule above. */
int nm_mesh_support(nm_mesh *m, const nm_control *c);
/* Two nodes with the same coordinates are an error (the Voronoi cells need distinct
 * points; usually unmerged mesh nodes or overlapping shapes). */
int nm_mesh_check_distinct(const nm_mesh *m);
double nm_mesh_total_volume(const nm_mesh *m);
const char *nm_elem_name(int kind);

/* ---- reader side: file ids, resolved by nm_rawmesh_build ---- */
typedef struct {
    long id;
    double x[3];
    int line;
} nm_rawnode;

typedef struct {
    int kind;           /* NM_ELEM_TET4 / NM_ELEM_HEX8 */
    long id;
    long node[8];       /* file node ids */
    int key;            /* ordering key (Gmsh physical volume rank), or 0 */
    int line;
} nm_rawelem;

typedef struct {
    long node;          /* file node id */
    int comp;           /* 0..2 */
    int force;          /* 0 displacement, 1 force */
    double value;
    int line;
    const char *what;   /* e.g. "packet 08", "physical group \"fix_x\"" (static or owned by caller) */
} nm_rawbc;

typedef struct {
    const char *path;
    int nnode, nelem, nbc, ncap, ecap, bcap;
    nm_rawnode *node;
    nm_rawelem *elem;
    nm_rawbc *bc;
    int nkey;                 /* ranges named by ordering key 1..nkey (Gmsh) */
    char (*keyname)[80];
    int keycap;
    int renumber_by_key;      /* order nodes by their elements' smallest key */
} nm_rawmesh;

void nm_rawmesh_init(nm_rawmesh *r, const char *path);
void nm_rawmesh_free(nm_rawmesh *r);
void nm_rawmesh_node(nm_rawmesh *r, long id, double x, double y, double z, int line);
void nm_rawmesh_elem(nm_rawmesh *r, int kind, long id, const long *nodes, int key, int line);
void nm_rawmesh_bc(nm_rawmesh *r, long node, int comp, int force, double value, int line,
                   const char *what);

/* Check and renumber: duplicate node ids, elements referencing undefined nodes, mixed
 * element types, boundary conditions on undefined nodes are errors; nodes no element
 * uses are dropped with a warning.  Nodes are numbered by ascending file id (or, with
 * renumber_by_key, by key then id).  Fills m (volumes and sizes not yet). */
int nm_rawmesh_build(nm_rawmesh *r, nm_mesh *m);

/* Readers.  nm_mesh_read chooses by extension: .msh Gmsh; .neu/.pat/.out Patran
 * neutral; .shape built-in shapes. */
int nm_shape_read(const char *path, nm_mesh *m);
int nm_patran_read(const char *path, nm_mesh *m);
int nm_gmsh_read(const char *path, nm_mesh *m);
int nm_mesh_read(const char *path, nm_mesh *m);

#endif
