/* cells.h - polyhedral integration cells (the Voronoi cells of SCNI), their faces and
 * vertices: the same data that the manual's boun.dat (vertex coordinates) and data.id
 * (per-cell volume and faces: outward normal, area, vertex numbers) hold.
 *
 * Cell L belongs to node L.  Faces of cell L are face_off[L] .. face_off[L+1]-1; the
 * vertices of face f are fv[fv_off[f] .. fv_off[f+1]-1], numbers into vx[], ordered
 * counter-clockwise seen from outside (right-hand rule gives the outward normal).
 */
#ifndef NM_CELLS_H
#define NM_CELLS_H

typedef struct {
    int ncell;        /* = number of nodes */
    double *vol;      /* [ncell] cell volume */
    int nface;
    int *face_off;    /* [ncell+1] */
    double *normal;   /* [3*nface] outward unit normal */
    double *area;     /* [nface] */
    int *nbr;         /* [nface] node on the other side of the face, -1 on the domain boundary
                         (unknown, -2, for faces read from data.id) */
    int *fv_off;      /* [nface+1] */
    int *fv;          /* [fv_off[nface]] 0-based vertex numbers */
    int nvert;
    double *vx;       /* [3*nvert] vertex coordinates */
} nm_cells;

/* Write boun.dat and data.id (manual ch. 2 and Figs 27, 29).  Every face is written
 * with the same number of vertex columns, *nv_per_face = the largest face's count;
 * shorter faces repeat their last vertex (readers drop repeated vertices).  These two
 * numbers go on input_coor.dat's last line. */
int nm_cells_write(const nm_cells *c, const char *boun_path, const char *dataid_path,
                   int *nvert_out, int *nv_per_face);

/* Read boun.dat and data.id for ncell cells; nvert and nv_per_face are the numbers of
 * input_coor.dat's last line (checked against the files). */
int nm_cells_read(const char *boun_path, const char *dataid_path, int ncell,
                  int nvert, int nv_per_face, nm_cells *c);

void nm_cells_free(nm_cells *c);

/* Checks used by tests and --check: sum of volumes; the largest |sum_f n_f A_f| over
 * cells relative to the cell's surface area (closure). */
double nm_cells_total_volume(const nm_cells *c);
double nm_cells_max_closure_error(const nm_cells *c, int *worst_cell);

#endif
