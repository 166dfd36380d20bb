/* output_vtk.c - VTK XML output for ParaView: one UnstructuredGrid .vtu per output step
 * and a .pvd collection that lists every file so far with its physical time.
 *
 * Format (docs/notes/output.md, shared/docs/reference-data.md section 6):
 *  - VTKFile version 1.0, header_type UInt64, byte_order LittleEndian (bytes are swapped
 *    at run time on a big-endian machine), all arrays in one raw <AppendedData> block:
 *    each array is an 8-byte byte count followed by its bytes, no padding; the offset=
 *    of an array counts from the byte after '_' and includes the earlier headers.
 *  - One VERTEX cell (type 1) per particle: connectivity i, offsets i+1 (end positions,
 *    both Int64), types UInt8.
 *  - FieldData TimeValue (Float64, the physical time) and NMAP_step (Int32).
 *  - PointData, in this order: displacement(3) velocity(3) stress(6) strain(6)
 *    von_mises eps_p damage damage_tension (Float64), body material (Int32).  Stress and
 *    strain are Voigt xx yy zz xy yz xz, the order ParaView uses for 6-component
 *    symmetric tensors.  A NULL optional array is written as zeros: every announced
 *    array is always written (an omitted one would shift every later offset).
 * Files are opened in binary mode so no newline translation touches the raw block.
 * Calls: error.h, mem.h, platform.h (nm_make_dir), output.h (nm_von_mises), libc, libm.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "output.h"
#include "platform.h"

/* ---------------------------------------------------------------- byte writer */

typedef struct {
    FILE *fp;
    int swap;                   /* 1 on a big-endian host: reverse each element */
    int ok;                     /* 0 after a write error */
    long nonfinite;             /* NaN/Inf values written (flagged with a warning) */
    size_t len;
    unsigned char buf[1 << 16];
} bytesink;

static int host_is_big_endian(void)
{
    uint16_t one = 1;
    unsigned char first;
    memcpy(&first, &one, 1);
    return first == 0;
}

static void sink_flush(bytesink *w)
{
    if (w->len && fwrite(w->buf, 1, w->len, w->fp) != w->len) w->ok = 0;
    w->len = 0;
}

/* Append one element of size bytes (native order) in little-endian order. */
static void sink_put(bytesink *w, const void *p, size_t size)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t k;
    if (w->len + size > sizeof w->buf) sink_flush(w);
    if (w->swap)
        for (k = 0; k < size; k++) w->buf[w->len + k] = c[size - 1 - k];
    else
        memcpy(w->buf + w->len, c, size);
    w->len += size;
}

static void put_u64(bytesink *w, uint64_t v) { sink_put(w, &v, 8); }
static void put_i64(bytesink *w, int64_t v) { sink_put(w, &v, 8); }
static void put_i32(bytesink *w, int32_t v) { sink_put(w, &v, 4); }
static void put_f64(bytesink *w, double v)
{
    if (!isfinite(v)) w->nonfinite++;
    sink_put(w, &v, 8);
}

/* ---------------------------------------------------------------- array table */

enum { SRC_TIME, SRC_STEP, SRC_F64, SRC_VM, SRC_I32, SRC_CONN, SRC_OFFS, SRC_TYPES };
enum { SEC_FIELD, SEC_POINTDATA, SEC_POINTS, SEC_CELLS };

typedef struct {
    const char *name;
    const char *vtype;     /* VTK type name */
    int ncomp;
    int src;               /* SRC_*: how the values are produced */
    int section;           /* SEC_*: where the array is announced */
    const double *d;       /* SRC_F64 source (may be NULL: zeros) */
    const int *iv;         /* SRC_I32 source (may be NULL: zeros) */
    uint64_t nbytes;       /* byte count written in the 8-byte header */
    uint64_t offset;       /* offset= attribute */
} vtk_array;

#define NARRAYS 16

static size_t type_size(const char *vtype)
{
    if (strcmp(vtype, "UInt8") == 0) return 1;
    if (strcmp(vtype, "Int32") == 0) return 4;
    return 8;   /* Float64, Int64 */
}

/* Fill the table in the order the arrays appear in the XML (and in the block). */
static int build_table(vtk_array *a, const nm_fields *f)
{
    int k = 0, i;
    uint64_t off = 0, n = (uint64_t)f->n;
#define ADD(nm, ty, nc, sr, se, dd, ii) do { vtk_array *p_ = &a[k++]; \
        p_->name = nm; p_->vtype = ty; p_->ncomp = nc; p_->src = sr; p_->section = se; \
        p_->d = dd; p_->iv = ii; } while (0)
    ADD("TimeValue", "Float64", 1, SRC_TIME, SEC_FIELD, NULL, NULL);
    ADD("NMAP_step", "Int32", 1, SRC_STEP, SEC_FIELD, NULL, NULL);
    ADD("displacement", "Float64", 3, SRC_F64, SEC_POINTDATA, f->u, NULL);
    ADD("velocity", "Float64", 3, SRC_F64, SEC_POINTDATA, f->v, NULL);
    ADD("stress", "Float64", 6, SRC_F64, SEC_POINTDATA, f->sig, NULL);
    ADD("strain", "Float64", 6, SRC_F64, SEC_POINTDATA, f->eps, NULL);
    ADD("von_mises", "Float64", 1, SRC_VM, SEC_POINTDATA, f->sig, NULL);
    ADD("eps_p", "Float64", 1, SRC_F64, SEC_POINTDATA, f->eps_p, NULL);
    ADD("damage", "Float64", 1, SRC_F64, SEC_POINTDATA, f->dmg_s, NULL);
    ADD("damage_tension", "Float64", 1, SRC_F64, SEC_POINTDATA, f->dmg_t, NULL);
    ADD("body", "Int32", 1, SRC_I32, SEC_POINTDATA, NULL, f->body);
    ADD("material", "Int32", 1, SRC_I32, SEC_POINTDATA, NULL, f->mat);
    ADD("Points", "Float64", 3, SRC_F64, SEC_POINTS, f->x, NULL);
    ADD("connectivity", "Int64", 1, SRC_CONN, SEC_CELLS, NULL, NULL);
    ADD("offsets", "Int64", 1, SRC_OFFS, SEC_CELLS, NULL, NULL);
    ADD("types", "UInt8", 1, SRC_TYPES, SEC_CELLS, NULL, NULL);
#undef ADD
    for (i = 0; i < k; i++) {
        uint64_t tuples = a[i].section == SEC_FIELD ? 1 : n;
        a[i].nbytes = tuples * (uint64_t)a[i].ncomp * type_size(a[i].vtype);
        a[i].offset = off;
        off += 8 + a[i].nbytes;
    }
    return k;
}

static void write_array_data(bytesink *w, const vtk_array *a, const nm_fields *f)
{
    int i, c;
    put_u64(w, a->nbytes);
    switch (a->src) {
    case SRC_TIME: put_f64(w, f->time); break;
    case SRC_STEP: put_i32(w, (int32_t)f->step); break;
    case SRC_F64:
        for (i = 0; i < f->n; i++)
            for (c = 0; c < a->ncomp; c++)
                put_f64(w, a->d ? a->d[(size_t)a->ncomp * (size_t)i + (size_t)c] : 0.0);
        break;
    case SRC_VM:
        for (i = 0; i < f->n; i++) put_f64(w, a->d ? nm_von_mises(a->d + 6 * (size_t)i) : 0.0);
        break;
    case SRC_I32:
        for (i = 0; i < f->n; i++) put_i32(w, (int32_t)(a->iv ? a->iv[i] : 0));
        break;
    case SRC_CONN:
        for (i = 0; i < f->n; i++) put_i64(w, (int64_t)i);
        break;
    case SRC_OFFS:
        for (i = 0; i < f->n; i++) put_i64(w, (int64_t)i + 1);
        break;
    case SRC_TYPES:
        for (i = 0; i < f->n; i++) { unsigned char one = 1; sink_put(w, &one, 1); }
        break;
    default: break;
    }
}

static void xml_array(FILE *fp, const vtk_array *a, const char *indent)
{
    fprintf(fp, "%s<DataArray type=\"%s\" Name=\"%s\"", indent, a->vtype, a->name);
    if (a->section == SEC_FIELD) fprintf(fp, " NumberOfTuples=\"1\"");
    if (a->ncomp > 1) fprintf(fp, " NumberOfComponents=\"%d\"", a->ncomp);
    fprintf(fp, " format=\"appended\" offset=\"%llu\"/>\n", (unsigned long long)a->offset);
}

static void xml_section(FILE *fp, const vtk_array *a, int na, int section, const char *indent)
{
    int i;
    for (i = 0; i < na; i++)
        if (a[i].section == section) xml_array(fp, &a[i], indent);
}

/* ---------------------------------------------------------------- paths */

/* The part of path after its last '/'. */
static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Create the directory that will hold file path (everything before its last '/'). */
static int make_parent(const char *path)
{
    char d[2048];
    const char *s = strrchr(path, '/');
    size_t len;
    if (!s || s == path) return NM_OK;
    len = (size_t)(s - path);
    if (len >= sizeof d) return nm_fail(path, 0, "cannot write (path too long)");
    memcpy(d, path, len);
    d[len] = '\0';
    if (nm_make_dir(d) != NM_OK)
        return nm_fail(path, 0, "cannot write (cannot create the directory)");
    return NM_OK;
}

static int series_path(char *out, size_t cap, const nm_vtk_series *s, const char *tail)
{
    int k = s->dir[0] ? snprintf(out, cap, "%s/%s%s", s->dir, s->prefix, tail)
                      : snprintf(out, cap, "%s%s", s->prefix, tail);
    if (k < 0 || (size_t)k >= cap)
        return nm_fail(s->dir, 0, "cannot write (path too long for prefix '%s')", s->prefix);
    return NM_OK;
}

/* Every VTK file is written as PATH.tmp and renamed when complete (platform.h
 * nm_out_*): never half-written, never through a symbolic link. */
static int open_binary(const char *path, nm_outfile *of, FILE **fp)
{
    *fp = NULL;
    if (make_parent(path) != NM_OK) return NM_ERR;
    if (nm_out_open(of, path) != NM_OK) return NM_ERR;
    *fp = of->fp;
    return NM_OK;
}

static int close_checked(nm_outfile *of, int ok)
{
    if (!ok) {
        nm_out_abort(of);
        nm_fail(of->path, 0, "cannot write (write error); the file was not written");
        nm_error_mark(NM_KIND_IO);
        return NM_ERR;
    }
    return nm_out_commit(of);
}

/* Write text with the XML special characters of an attribute value escaped. */
static void xml_escaped(FILE *fp, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

/* ---------------------------------------------------------------- .vtu */

static int write_vtu(const char *path, const nm_fields *f)
{
    static bytesink w;          /* 64 KiB buffer: static to keep it off the stack */
    vtk_array a[NARRAYS];
    nm_outfile of;
    FILE *fp;
    int na, i;

    na = build_table(a, f);
    if (open_binary(path, &of, &fp) != NM_OK) return NM_ERR;
    fprintf(fp, "<?xml version=\"1.0\"?>\n");
    fprintf(fp, "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
                "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    fprintf(fp, "  <UnstructuredGrid>\n    <FieldData>\n");
    xml_section(fp, a, na, SEC_FIELD, "      ");
    fprintf(fp, "    </FieldData>\n");
    fprintf(fp, "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n", f->n, f->n);
    fprintf(fp, "      <PointData Scalars=\"von_mises\" Vectors=\"velocity\">\n");
    xml_section(fp, a, na, SEC_POINTDATA, "        ");
    fprintf(fp, "      </PointData>\n      <Points>\n");
    xml_section(fp, a, na, SEC_POINTS, "        ");
    fprintf(fp, "      </Points>\n      <Cells>\n");
    xml_section(fp, a, na, SEC_CELLS, "        ");
    fprintf(fp, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n");
    fprintf(fp, "  <AppendedData encoding=\"raw\">\n   _");

    w.fp = fp;
    w.swap = host_is_big_endian();
    w.ok = 1;
    w.nonfinite = 0;
    w.len = 0;
    for (i = 0; i < na; i++) write_array_data(&w, &a[i], f);
    sink_flush(&w);
    fprintf(fp, "\n  </AppendedData>\n</VTKFile>\n");
    if (close_checked(&of, w.ok) != NM_OK) return NM_ERR;
    if (w.nonfinite > 0)
        nm_warn(path, 0, "%ld NaN or Inf values written (step %d); ParaView's colour "
                "ranges will break", w.nonfinite, f->step);
    return NM_OK;
}

/* ---------------------------------------------------------------- .pvd and the series */

static int write_pvd(const nm_vtk_series *s)
{
    char path[2048], file[300];
    nm_outfile of;
    FILE *fp;
    int i;
    if (series_path(path, sizeof path, s, ".pvd") != NM_OK) return NM_ERR;
    /* the old collection is replaced in one step (rename), so a reader never sees half
     * a file */
    if (open_binary(path, &of, &fp) != NM_OK) return NM_ERR;
    fprintf(fp, "<?xml version=\"1.0\"?>\n");
    fprintf(fp, "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    fprintf(fp, "  <Collection>\n");
    for (i = 0; i < s->nfiles; i++) {
        snprintf(file, sizeof file, "%s_%06d.vtu", base_name(s->prefix), i);
        fprintf(fp, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"",
                s->times[i]);
        xml_escaped(fp, file);
        fprintf(fp, "\"/>\n");
    }
    fprintf(fp, "  </Collection>\n</VTKFile>\n");
    return close_checked(&of, 1);
}

void nm_vtk_series_init(nm_vtk_series *s, const char *dir, const char *prefix)
{
    memset(s, 0, sizeof *s);
    snprintf(s->dir, sizeof s->dir, "%s", dir ? dir : "");
    snprintf(s->prefix, sizeof s->prefix, "%s", prefix && prefix[0] ? prefix : "nmap");
}

int nm_vtk_write_step(nm_vtk_series *s, const nm_fields *f)
{
    char path[2048], tail[32];
    if (!f || f->n <= 0)
        return nm_fail(s->dir, 0, "VTK output: no particles to write (ParaView needs "
                       "NumberOfPoints > 0)");
    if (!f->x) return nm_fail(s->dir, 0, "VTK output: coordinates missing");
    snprintf(tail, sizeof tail, "_%06d.vtu", s->nfiles);
    if (series_path(path, sizeof path, s, tail) != NM_OK) return NM_ERR;
    if (write_vtu(path, f) != NM_OK) return NM_ERR;
    if (s->nfiles > 0 && !(f->time > s->times[s->nfiles - 1]))
        nm_warn(path, 0, "time %.17g is not after the previous output's %.17g; ParaView "
                "orders a .pvd by time", f->time, s->times[s->nfiles - 1]);
    if (s->nfiles == s->cap) {
        int cap = s->cap ? 2 * s->cap : 16;
        s->times = (double *)nm_realloc(s->times, (size_t)cap, sizeof *s->times, "VTK times");
        s->steps = (int *)nm_realloc(s->steps, (size_t)cap, sizeof *s->steps, "VTK steps");
        s->cap = cap;
    }
    s->times[s->nfiles] = f->time;
    s->steps[s->nfiles] = f->step;
    s->nfiles++;
    return write_pvd(s);
}

void nm_vtk_series_free(nm_vtk_series *s)
{
    nm_free(s->times);
    nm_free(s->steps);
    s->times = NULL;
    s->steps = NULL;
    s->nfiles = s->cap = 0;
}
