/* prepro.c - "nmap prepro MESHFILE NMAP_Input.dat -o CASE_DIR": the manual's NMAP_PREPRO
 * (chapter 2).  Reads a mesh (Gmsh .msh, Patran neutral .neu/.pat/.out) or a built-in
 * shape description (.shape) and the control file, and writes every model file of the
 * case into CASE_DIR, with a copy of the control file.  Prints a short summary (node
 * ranges of the shapes or physical volumes, so the control file's groups can be
 * written).  Calls: input_control, prepro_mesh and its readers, model_write, platform. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "control.h"
#include "error.h"
#include "mem.h"
#include "model_write.h"
#include "platform.h"
#include "prepro.h"
#include "prepro_mesh.h"

void nm_prepro_usage(void)
{
    printf("usage: nmap prepro MESHFILE NMAP_Input.dat -o CASE_DIR\n"
           "\n"
           "Writes the NMAP model files of a case: input_coor.dat, input_dila.dat,\n"
           "input_id.dat, input_initial.dat, input_bound.dat, input_nforce.dat,\n"
           "input_fem.dat, and boun.dat + data.id (LSEMI = 0, SCNI) or XVOL.dat\n"
           "(LSEMI = 1, SNNI), plus a copy of the control file.\n"
           "\n"
           "MESHFILE by extension:\n"
           "  .msh            Gmsh, ASCII format 2.2 or 4.1 (TET4 or HEX8; physical groups\n"
           "                  fix_xyz, disp_x=0.1, force_z=-100 give boundary conditions)\n"
           "  .neu .pat .out  Patran neutral file (packets 25 26 01 02 07 08 99)\n"
           "  .shape          built-in shapes: box, plate, cylinder, sphere, jitter, and\n"
           "                  fix / disp / force on planes x=V, y=V, z=V, node=N, all\n"
           "See docs/notes/prepro.md.\n");
}

/* Copy the control file into dir (read whole first, so dir may hold the source). */
static int copy_control(const char *src, const char *dir)
{
    char dst[1200];
    FILE *f = nm_open_read_regular(src);
    nm_outfile of;
    char *buf = NULL;
    size_t n = 0, cap = 0, got;
    int rc;
    if (!f) return NM_ERR;
    do {
        if (n + 4096 > cap) {
            cap = cap ? 2 * cap : 65536;
            buf = nm_realloc(buf, cap, 1, "control file copy");
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
    } while (got > 0);
    rc = ferror(f);
    fclose(f);
    if (rc) {
        nm_free(buf);
        return nm_fail(src, 0, "read failed");
    }
    snprintf(dst, sizeof dst, "%s/NMAP_Input.dat", dir);
    if (nm_out_open(&of, dst) != NM_OK) {
        nm_free(buf);
        return NM_ERR;
    }
    fwrite(buf, 1, n, of.fp);   /* checked by nm_out_commit (the stream's error flag) */
    nm_free(buf);
    return nm_out_commit(&of);
}

static int is_shape_file(const char *path)
{
    size_t n = strlen(path);
    return n >= 6 && strcmp(path + n - 6, ".shape") == 0;
}

/* The control file's CMESH must name the mesh's element type. */
static int check_cmesh(const nm_mesh *m, const nm_control *c, const char *mesh_path)
{
    char want = m->kind == NM_ELEM_HEX8 ? 'H' : m->kind == NM_ELEM_TET4 ? 'T' : 0;
    if (!want || c->cmesh == want) return NM_OK;
    if (is_shape_file(mesh_path)) {
        nm_warn(c->path, 0, "CMESH = '%c' but the shapes give %s cells", c->cmesh,
                nm_elem_name(m->kind));
        return NM_OK;
    }
    return nm_fail(c->path, 0, "CMESH: the mesh %s has %s elements, so CMESH must be '%c', "
                   "found '%c'", mesh_path, nm_elem_name(m->kind), want, c->cmesh);
}

static int run(const char *mesh_path, const char *control_path, const char *dir)
{
    nm_control c;
    nm_mesh m;
    nm_case_summary s;
    int i, rc = NM_ERR;
    memset(&c, 0, sizeof c);
    nm_mesh_init(&m);
    if (nm_control_read(control_path, &c)) goto done;
    if (nm_mesh_read(mesh_path, &m)) goto done;
    if (check_cmesh(&m, &c, mesh_path) || nm_mesh_volumes(&m) || nm_mesh_support(&m, &c)
        || nm_mesh_check_distinct(&m))
        goto done;
    printf("prepro: %s: %d nodes, %d %s elements, volume %.10g\n", mesh_path, m.n, m.nelem,
           nm_elem_name(m.kind), nm_mesh_total_volume(&m));
    for (i = 0; i < m.nrange; i++)
        printf("  nodes %d-%d: %s\n", m.range[i].first + 1, m.range[i].first + m.range[i].count,
               m.range[i].name);
    if (nm_make_dir(dir) || copy_control(control_path, dir)) goto done;
    if (nm_write_case(&m, &c, dir, &s)) goto done;
    printf("  %d fixed dofs, %d nodes with prescribed displacement, %d with force, "
           "%d with initial displacement, %d with initial velocity\n", s.nfixed,
           s.nprescribed, s.nforced, s.nidis, s.nvel);
    if (s.scni)
        printf("  SCNI cells: total volume %.10g (nodal volumes %.10g), %d vertices, %d per face\n",
               s.cell_volume, s.volume, s.nvert, s.nvface);
    else
        printf("  SNNI: XVOL.dat written\n");
    printf("  wrote %s\n", dir);
    rc = NM_OK;
done:
    nm_mesh_free(&m);
    nm_control_free(&c);
    return rc;
}

int nm_prepro_main(int argc, char **argv)
{
    const char *pos[2] = {NULL, NULL}, *dir = NULL;
    int i, npos = 0;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            nm_prepro_usage();
            return 0;
        } else if (strcmp(argv[i], "-o") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "error: prepro: -o needs a directory\n");
                return 1;
            }
            dir = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "error: prepro: unknown option '%s' (see nmap prepro --help)\n", argv[i]);
            return 1;
        } else if (npos < 2) {
            pos[npos++] = argv[i];
        } else {
            fprintf(stderr, "error: prepro: unexpected argument '%s' (see nmap prepro --help)\n", argv[i]);
            return 1;
        }
    }
    if (npos != 2 || !dir) {
        fprintf(stderr, "error: prepro: expected MESHFILE NMAP_Input.dat -o CASE_DIR "
                "(see nmap prepro --help)\n");
        return 1;
    }
    nm_clear_error();
    if (run(pos[0], pos[1], dir) != NM_OK) {
        fprintf(stderr, "error: %s\n", nm_errmsg());
        return 1;
    }
    return 0;
}
