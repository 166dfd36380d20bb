/* test_output.c - the result writers (output_nmap.c, output_vtk.c): DISP/SIGEP text and
 * binary read back value by value, file names, von Mises, the .vtu appended block walked
 * array by array against its XML offsets, the .pvd, I/O errors, determinism, the echo. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "error.h"
#include "output.h"

/* ---------------------------------------------------------------- helpers */

/* Whole file into a malloc'ed buffer (NUL added); *len = byte count.  NULL on failure. */
static unsigned char *read_bytes(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    long n;
    *len = 0;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
    if (buf) { buf[n] = 0; *len = (size_t)n; }
    fclose(f);
    return buf;
}

static int file_exists(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    fclose(f);
    return 1;
}

/* Start a test from an empty directory, so files of an earlier run cannot make a
 * check pass. */
static const char *fresh_dir(char *buf, size_t cap, const char *name)
{
    nm_test_path(buf, cap, name);
    nm_test_system("rm -rf '%s'", buf);
    return buf;
}

static uint64_t le64(const unsigned char *p)
{
    uint64_t v = 0;
    int k;
    for (k = 7; k >= 0; k--) v = (v << 8) | p[k];
    return v;
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static double lef64(const unsigned char *p)
{
    uint64_t v = le64(p);
    double d;
    memcpy(&d, &v, 8);
    return d;
}

/* A made-up 3-node field with awkward values (negative, tiny, huge, 1/3). */
typedef struct {
    double x[9], u[9], v[9], sig[18], eps[18], ep[3], ds[3], dt[3];
    int body[3], mat[3];
    nm_fields f;
} field3;

static void make_field3(field3 *s, int step, double time)
{
    int i, k;
    memset(s, 0, sizeof *s);
    for (i = 0; i < 3; i++) {
        for (k = 0; k < 3; k++) {
            s->x[3 * i + k] = 0.1 * (i + 1) + k / 3.0;
            s->u[3 * i + k] = -1.0e-7 * (i + 1) * (k + 1);
            s->v[3 * i + k] = 227.5 * (k - 1) + i * 1e-300;
        }
        for (k = 0; k < 6; k++) {
            s->sig[6 * i + k] = (k < 3 ? -2.9e7 : 4.1e6) * (i + 1) + k;
            s->eps[6 * i + k] = 1.0e-3 / (k + 1) - i * 1e-5;
        }
        s->ep[i] = 0.01 * i;
        s->ds[i] = 0.25 * i;
        s->dt[i] = 1.0 - 0.5 * i;
        s->body[i] = 1 + (i == 2);
        s->mat[i] = 7 + i;
    }
    s->f.n = 3;
    s->f.step = step;
    s->f.time = time;
    s->f.x = s->x;
    s->f.u = s->u;
    s->f.v = s->v;
    s->f.sig = s->sig;
    s->f.eps = s->eps;
    s->f.eps_p = s->ep;
    s->f.dmg_s = s->ds;
    s->f.dmg_t = s->dt;
    s->f.body = s->body;
    s->f.mat = s->mat;
    s->f.idid = 3;
}

/* Split text into lines and each line into numbers; returns the number of lines read
 * (up to maxl), ncol[l] the column count, val[l][c] the values. */
static int parse_table(const char *text, int maxl, int maxc, int *ncol, double *val)
{
    char *copy = malloc(strlen(text) + 1), *line;
    int nl = 0;
    strcpy(copy, text);
    line = copy;
    while (line && *line && nl < maxl) {
        char *end = strchr(line, '\n');
        char *p;
        if (end) *end = '\0';
        ncol[nl] = 0;
        p = line;
        for (;;) {
            char *q;
            double d = strtod(p, &q);
            if (q == p) break;
            if (ncol[nl] < maxc) val[nl * maxc + ncol[nl]] = d;
            ncol[nl]++;
            p = q;
        }
        nl++;
        line = end ? end + 1 : NULL;
    }
    free(copy);
    return nl;
}

/* ---------------------------------------------------------------- DISP / SIGEP */

NM_TEST(output_disp_ascii_values) {
    char dir[512], path[600];
    char *text;
    field3 s;
    int ncol[8], nl, i;
    double val[8 * 16];
    make_field3(&s, 7, 1.5e-6);
    fresh_dir(dir, sizeof dir, "out_ascii");
    CHECK(nm_write_disp(dir, &s.f, 0) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/DISP_007.OUT", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (!text) return;
    nl = parse_table(text, 8, 16, ncol, val);
    CHECK(nl == 4, "lines %d", nl);
    CHECK(ncol[0] == 1 && val[0] == 3.0, "row 1: %d cols, %g", ncol[0], val[0]);
    for (i = 0; i < 3 && i + 1 < nl; i++) {
        const double *r = &val[(i + 1) * 16];
        CHECK(ncol[i + 1] == 10, "node %d: %d columns", i + 1, ncol[i + 1]);
        CHECK(r[0] == i + 1, "node number %g", r[0]);
        CHECK(r[1] == s.x[3 * i] && r[2] == s.x[3 * i + 1] && r[3] == s.x[3 * i + 2],
              "coordinates of node %d do not round-trip", i + 1);
        CHECK(r[4] == s.ds[i], "shear damage %g", r[4]);
        CHECK(r[5] == 3.0, "IDID %g", r[5]);
        CHECK(r[6] == s.v[3 * i] && r[7] == s.v[3 * i + 1] && r[8] == s.v[3 * i + 2],
              "velocity of node %d: %.17g %.17g %.17g", i + 1, r[6], r[7], r[8]);
        CHECK(r[9] == s.dt[i], "tension damage %g", r[9]);
    }
    /* Fortran-like E format, 17 significant digits */
    CHECK(strstr(text, "E+") != NULL || strstr(text, "E-") != NULL, "no E format");
    free(text);
}

NM_TEST(output_sigep_ascii_values) {
    char dir[512], path[600];
    char *text;
    field3 s;
    int ncol[8], nl, i, k;
    double val[8 * 16];
    make_field3(&s, 250, 2.0);
    s.f.eps_p = NULL;        /* optional arrays do not matter for SIGEP */
    fresh_dir(dir, sizeof dir, "out_ascii");
    CHECK(nm_write_sigep(dir, &s.f, 0) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/SIGEP_250.OUT", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (!text) return;
    nl = parse_table(text, 8, 16, ncol, val);
    CHECK(nl == 4, "lines %d", nl);
    CHECK(ncol[0] == 1 && val[0] == 3.0, "row 1: %d cols, %g", ncol[0], val[0]);
    for (i = 0; i < 3 && i + 1 < nl; i++) {
        const double *r = &val[(i + 1) * 16];
        CHECK(ncol[i + 1] == 14, "node %d: %d columns", i + 1, ncol[i + 1]);
        CHECK(r[0] == i + 1, "node number %g", r[0]);
        for (k = 0; k < 6; k++) {
            CHECK(r[1 + k] == s.sig[6 * i + k], "stress %d of node %d: %.17g", k, i + 1, r[1 + k]);
            CHECK(r[7 + k] == s.eps[6 * i + k], "strain %d of node %d: %.17g", k, i + 1, r[7 + k]);
        }
        CHECK(r[13] == nm_von_mises(&s.sig[6 * i]), "von Mises %.17g", r[13]);
        CHECK(r[13] > 0.0, "von Mises %g", r[13]);
    }
    free(text);
}

NM_TEST(output_step_file_names) {
    static const int steps[4] = { 0, 7, 250, 12345 };
    static const char *const dn[4] = { "DISP_000.OUT", "DISP_007.OUT", "DISP_250.OUT",
                                       "DISP_12345.OUT" };
    static const char *const sn[4] = { "SIGEP_000.OUT", "SIGEP_007.OUT", "SIGEP_250.OUT",
                                       "SIGEP_12345.OUT" };
    char dir[512], path[700];
    field3 s;
    int k;
    fresh_dir(dir, sizeof dir, "out_names");
    strcat(dir, "/deeper/still");        /* the writers create missing parents */
    for (k = 0; k < 4; k++) {
        make_field3(&s, steps[k], 0.0);
        CHECK(nm_write_disp(dir, &s.f, 0) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_sigep(dir, &s.f, k % 2) == NM_OK, "%s", nm_errmsg());
        snprintf(path, sizeof path, "%s/%s", dir, dn[k]);
        CHECK(file_exists(path), "missing %s", path);
        snprintf(path, sizeof path, "%s/%s", dir, sn[k]);
        CHECK(file_exists(path), "missing %s", path);
    }
    snprintf(path, sizeof path, "%s/DISP_12345.OUT", dir);
    CHECK(file_exists(path), "missing %s", path);
    snprintf(path, sizeof path, "%s/DISP_0.OUT", dir);
    CHECK(!file_exists(path), "unpadded name %s written", path);
}

NM_TEST(output_disp_binary_readback) {
    char dir[512], path[600];
    unsigned char *b;
    size_t len;
    field3 s;
    int i;
    make_field3(&s, 12, 0.0);
    s.f.dmg_t = NULL;        /* written as zeros */
    s.f.idid = 2;
    fresh_dir(dir, sizeof dir, "out_bin");
    CHECK(nm_write_disp(dir, &s.f, 1) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/DISP_012.OUT", dir);
    b = read_bytes(path, &len);
    CHECK(b != NULL, "no %s", path);
    if (!b) return;
    CHECK(len == 20 + 3 * (4 + 9 * 8), "size %lu", (unsigned long)len);
    if (len == 20 + 3 * (4 + 9 * 8)) {
        CHECK(memcmp(b, "NMAPDISP", 8) == 0, "magic %.8s", (const char *)b);
        CHECK(le32(b + 8) == 1, "version %u", (unsigned)le32(b + 8));
        CHECK(le32(b + 12) == 10, "columns %u", (unsigned)le32(b + 12));
        CHECK(le32(b + 16) == 3, "node count %u", (unsigned)le32(b + 16));
        for (i = 0; i < 3; i++) {
            const unsigned char *r = b + 20 + i * (4 + 72);
            CHECK(le32(r) == (uint32_t)(i + 1), "node number %u", (unsigned)le32(r));
            CHECK(lef64(r + 4) == s.x[3 * i] && lef64(r + 12) == s.x[3 * i + 1] &&
                  lef64(r + 20) == s.x[3 * i + 2], "coordinates of node %d", i + 1);
            CHECK(lef64(r + 28) == s.ds[i], "shear damage %g", lef64(r + 28));
            CHECK(lef64(r + 36) == 2.0, "IDID %g", lef64(r + 36));
            CHECK(lef64(r + 44) == s.v[3 * i] && lef64(r + 60) == s.v[3 * i + 2],
                  "velocity of node %d", i + 1);
            CHECK(lef64(r + 68) == 0.0, "NULL tension damage written as %g", lef64(r + 68));
        }
    }
    free(b);
    /* binary SIGEP: header kind and size */
    CHECK(nm_write_sigep(dir, &s.f, 1) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/SIGEP_012.OUT", dir);
    b = read_bytes(path, &len);
    CHECK(b && len == 20 + 3 * (4 + 13 * 8), "SIGEP size %lu", (unsigned long)len);
    if (b && len == 20 + 3 * (4 + 13 * 8)) {
        CHECK(memcmp(b, "NMAPSIGE", 8) == 0 && le32(b + 12) == 14, "SIGEP header");
        CHECK(lef64(b + 20 + 4 + 12 * 8) == nm_von_mises(s.sig), "SIGEP von Mises");
    }
    free(b);
}

NM_TEST(output_von_mises_cases) {
    double uni[6] = { 250.0, 0, 0, 0, 0, 0 };
    double unic[6] = { 0, -3.5, 0, 0, 0, 0 };
    double shear[6] = { 0, 0, 0, 0, 40.0, 0 };
    double hydro[6] = { -7e8, -7e8, -7e8, 0, 0, 0 };
    double mixed[6] = { 10, 0, 0, 5, 0, 0 };   /* principal 5 +- 5 sqrt2 */
    double p1 = 5 + 5 * sqrt(2.0), p2 = 5 - 5 * sqrt(2.0);
    CHECK_NEAR(nm_von_mises(uni), 250.0, 1e-15);
    CHECK_NEAR(nm_von_mises(unic), 3.5, 1e-15);
    CHECK_NEAR(nm_von_mises(shear), sqrt(3.0) * 40.0, 1e-15);
    CHECK(nm_von_mises(hydro) == 0.0, "hydrostatic %g", nm_von_mises(hydro));
    CHECK_NEAR(nm_von_mises(mixed), sqrt(p1 * p1 - p1 * p2 + p2 * p2), 1e-14);
}

/* ---------------------------------------------------------------- VTK */

/* Value of attribute attr in the tag that starts at tag (up to its '>'); "" if absent. */
static void tag_attr(const char *tag, const char *attr, char *out, size_t cap)
{
    const char *end = strchr(tag, '>');
    char key[64];
    const char *p;
    out[0] = '\0';
    snprintf(key, sizeof key, " %s=\"", attr);
    p = strstr(tag, key);
    if (!p || (end && p > end)) return;
    p += strlen(key);
    {
        const char *q = strchr(p, '"');
        size_t n = q ? (size_t)(q - p) : 0;
        if (n >= cap) n = cap - 1;
        memcpy(out, p, n);
        out[n] = '\0';
    }
}

typedef struct { char name[64]; char type[16]; int ncomp; unsigned long long off; } arr_info;

/* Walk a .vtu: check the header, collect the DataArrays in XML order, verify that the
 * offsets and 8-byte headers agree with the byte counts and that the block ends right
 * before </AppendedData>.  Returns the number of arrays (0 on a failed check) and
 * sets *data to the first byte after '_'. */
static int walk_vtu(const unsigned char *buf, size_t len, int npts, arr_info *a, int maxa,
                    const unsigned char **data)
{
    const char *text = (const char *)buf;
    const char *p, *us, *endtag;
    char v[64];
    int na = 0, k, failed = nm_test_failed_checks;
    unsigned long long pos = 0;
    us = strstr(text, "<AppendedData encoding=\"raw\">");
    CHECK(us != NULL, "no raw AppendedData");
    if (!us) return 0;
    {
        static const char head[] = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" "
            "version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
        CHECK(strncmp(text, head, sizeof head - 1) == 0, "header: %.140s", text);
    }
    p = strstr(text, "<Piece ");
    CHECK(p != NULL, "no Piece");
    if (p) {
        tag_attr(p, "NumberOfPoints", v, sizeof v);
        CHECK(atoi(v) == npts, "NumberOfPoints %s", v);
        tag_attr(p, "NumberOfCells", v, sizeof v);
        CHECK(atoi(v) == npts, "NumberOfCells %s", v);
    }
    CHECK(strstr(text, "<FieldData>") != NULL && strstr(text, "Name=\"TimeValue\""),
          "no TimeValue field data");
    for (p = strstr(text, "<DataArray"); p && p < us; p = strstr(p + 1, "<DataArray")) {
        if (na == maxa) break;
        tag_attr(p, "Name", a[na].name, sizeof a[na].name);
        tag_attr(p, "type", a[na].type, sizeof a[na].type);
        tag_attr(p, "NumberOfComponents", v, sizeof v);
        a[na].ncomp = v[0] ? atoi(v) : 1;
        tag_attr(p, "format", v, sizeof v);
        CHECK(strcmp(v, "appended") == 0, "%s format %s", a[na].name, v);
        tag_attr(p, "offset", v, sizeof v);
        CHECK(v[0] != '\0', "%s has no offset", a[na].name);
        a[na].off = strtoull(v, NULL, 10);
        na++;
    }
    us = strchr(us, '_');
    CHECK(us != NULL, "no underscore");
    if (!us) return 0;
    *data = (const unsigned char *)us + 1;
    for (k = 0; k < na; k++) {
        size_t esz = strcmp(a[k].type, "UInt8") == 0 ? 1 : strcmp(a[k].type, "Int32") == 0 ? 4 : 8;
        size_t tuples = strcmp(a[k].name, "TimeValue") == 0 || strcmp(a[k].name, "NMAP_step") == 0
                        ? 1 : (size_t)npts;
        unsigned long long want = (unsigned long long)(tuples * esz * (size_t)a[k].ncomp);
        unsigned long long hdr;
        CHECK(a[k].off == pos, "%s offset %llu, expected %llu", a[k].name, a[k].off, pos);
        if ((size_t)(*data - buf) + pos + 8 > len) {
            CHECK(0, "%s runs past the end of the file", a[k].name);
            return 0;
        }
        hdr = (unsigned long long)le64(*data + pos);
        CHECK(hdr == want, "%s header %llu, expected %llu bytes", a[k].name, hdr, want);
        pos += 8 + hdr;
    }
    endtag = strstr((const char *)*data + pos, "</AppendedData>");
    CHECK(endtag != NULL, "no </AppendedData> after the block");
    if (endtag) {
        const char *q;
        for (q = (const char *)*data + pos; q < endtag; q++)
            CHECK(*q == '\n' || *q == ' ', "byte %d between the block and the end tag",
                  (int)(unsigned char)*q);
    }
    return nm_test_failed_checks == failed ? na : 0;
}

static const arr_info *find_arr(const arr_info *a, int na, const char *name)
{
    int k;
    for (k = 0; k < na; k++) if (strcmp(a[k].name, name) == 0) return &a[k];
    return NULL;
}

NM_TEST(output_vtu_appended_layout) {
    static const char *const names[] = { "displacement", "velocity", "stress", "strain",
        "von_mises", "eps_p", "damage", "damage_tension", "body", "material", "connectivity",
        "offsets", "types" };
    static const int ncomp[] = { 3, 3, 6, 6, 1, 1, 1, 1, 1, 1, 1, 1, 1 };
    char dir[512], path[600];
    unsigned char *b;
    const unsigned char *data = NULL;
    size_t len;
    arr_info a[32];
    int na, k, i;
    field3 s;
    nm_vtk_series ser;
    make_field3(&s, 40, 3.25e-5);
    s.f.u = NULL;            /* optional arrays: zeros, never omitted */
    s.f.eps_p = NULL;
    s.f.mat = NULL;
    fresh_dir(dir, sizeof dir, "vtk_layout");
    nm_vtk_series_init(&ser, dir, "part");
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
    nm_vtk_series_free(&ser);
    snprintf(path, sizeof path, "%s/part_000000.vtu", dir);
    b = read_bytes(path, &len);
    CHECK(b != NULL, "no %s", path);
    if (!b) return;
    na = walk_vtu(b, len, 3, a, 32, &data);
    CHECK(na == 16, "%d arrays", na);
    for (k = 0; k < (int)(sizeof names / sizeof names[0]); k++) {
        const arr_info *p = find_arr(a, na, names[k]);
        CHECK(p != NULL, "array %s missing", names[k]);
        if (p) CHECK(p->ncomp == ncomp[k], "%s has %d components", names[k], p->ncomp);
    }
    CHECK(find_arr(a, na, "connectivity") && strcmp(find_arr(a, na, "connectivity")->type,
          find_arr(a, na, "offsets")->type) == 0, "connectivity and offsets differ in type");
    if (na == 16 && data) {
        const arr_info *p;
        p = find_arr(a, na, "TimeValue");
        CHECK(lef64(data + p->off + 8) == 3.25e-5, "TimeValue %.17g", lef64(data + p->off + 8));
        p = find_arr(a, na, "Points");
        for (i = 0; i < 9; i++)
            CHECK(lef64(data + p->off + 8 + 8 * i) == s.x[i], "point coordinate %d", i);
        p = find_arr(a, na, "velocity");
        CHECK(lef64(data + p->off + 8 + 8 * 5) == s.v[5], "velocity[5]");
        p = find_arr(a, na, "displacement");
        for (i = 0; i < 9; i++)
            CHECK(lef64(data + p->off + 8 + 8 * i) == 0.0, "NULL displacement not zero");
        p = find_arr(a, na, "stress");
        CHECK(lef64(data + p->off + 8 + 8 * 10) == s.sig[10], "stress[10]");
        p = find_arr(a, na, "von_mises");
        CHECK(lef64(data + p->off + 8 + 16) == nm_von_mises(s.sig + 12), "von Mises node 3");
        p = find_arr(a, na, "damage_tension");
        CHECK(lef64(data + p->off + 8 + 8) == s.dt[1], "damage_tension node 2");
        p = find_arr(a, na, "body");
        CHECK(le32(data + p->off + 8 + 8) == 2, "body of node 3 = %u",
              (unsigned)le32(data + p->off + 8 + 8));
        p = find_arr(a, na, "material");
        CHECK(le32(data + p->off + 8 + 4) == 0, "NULL material not zero");
        p = find_arr(a, na, "offsets");
        for (i = 0; i < 3; i++)
            CHECK(le64(data + p->off + 8 + 8 * i) == (uint64_t)(i + 1), "offsets[%d]", i);
        p = find_arr(a, na, "connectivity");
        CHECK(le64(data + p->off + 8 + 16) == 2, "connectivity[2]");
        p = find_arr(a, na, "types");
        CHECK(data[p->off + 8] == 1 && data[p->off + 10] == 1, "cell type not VERTEX");
    }
    free(b);
}

NM_TEST(output_pvd_lists_steps) {
    static const double times[4] = { 0.0, 1.0e-6, 1.0e-5 / 3.0, 0.1 };
    char dir[512], path[600], want[128];
    char *text;
    const char *p;
    field3 s;
    nm_vtk_series ser;
    int k;
    fresh_dir(dir, sizeof dir, "vtk_pvd");
    nm_vtk_series_init(&ser, dir, "run");
    for (k = 0; k < 4; k++) {
        make_field3(&s, 100 * k, times[k]);
        CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
        snprintf(path, sizeof path, "%s/run_%06d.vtu", dir, k);
        CHECK(file_exists(path), "missing %s", path);
    }
    CHECK(ser.nfiles == 4, "nfiles %d", ser.nfiles);
    CHECK(ser.steps && ser.steps[3] == 300, "steps not recorded");
    nm_vtk_series_free(&ser);
    snprintf(path, sizeof path, "%s/run.pvd", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (!text) return;
    CHECK(strstr(text, "<VTKFile type=\"Collection\"") != NULL, "not a collection");
    p = text;
    for (k = 0; k < 4; k++) {
        char v[64];
        const char *ds = strstr(p, "<DataSet ");
        CHECK(ds != NULL, "DataSet %d missing", k);
        if (!ds) break;
        tag_attr(ds, "file", v, sizeof v);
        snprintf(want, sizeof want, "run_%06d.vtu", k);
        CHECK(strcmp(v, want) == 0, "DataSet %d file %s", k, v);
        tag_attr(ds, "timestep", v, sizeof v);
        CHECK(strtod(v, NULL) == times[k], "DataSet %d timestep %s", k, v);
        p = ds + 1;
    }
    CHECK(strstr(p, "<DataSet ") == NULL, "more than 4 DataSets");
    snprintf(path, sizeof path, "%s/run.pvd.tmp", dir);
    CHECK(!file_exists(path), "temporary %s left behind", path);
    free(text);
}

/* ---------------------------------------------------------------- errors, determinism */

NM_TEST(output_unwritable_path_fails) {
    char blocker[512], dir[600], path[700];
    field3 s;
    nm_vtk_series ser;
    double mass[3] = { 1, 2, 3 };
    make_field3(&s, 0, 0.0);
    nm_test_path(blocker, sizeof blocker, "blocker_file");
    CHECK(nm_test_write_file(blocker, "not a directory\n") == 0, "cannot make %s", blocker);
    snprintf(dir, sizeof dir, "%s/sub", blocker);

    nm_clear_error();
    CHECK(nm_write_disp(dir, &s.f, 0) == NM_ERR, "DISP under a file succeeded");
    snprintf(path, sizeof path, "%s/DISP_000.OUT", dir);
    CHECK(strstr(nm_errmsg(), path) != NULL, "message lacks the path: %s", nm_errmsg());
    CHECK(strstr(nm_errmsg(), "cannot write") != NULL, "message: %s", nm_errmsg());

    nm_clear_error();
    CHECK(nm_write_nodal_mass(dir, 3, mass) == NM_ERR, "NodalMass under a file succeeded");
    CHECK(strstr(nm_errmsg(), "NodalMass.OUT") != NULL, "message: %s", nm_errmsg());

    nm_clear_error();
    nm_vtk_series_init(&ser, dir, "p");
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_ERR, "vtu under a file succeeded");
    CHECK(strstr(nm_errmsg(), "p_000000.vtu") != NULL && strstr(nm_errmsg(), blocker),
          "message: %s", nm_errmsg());
    CHECK(ser.nfiles == 0, "failed file counted");
    nm_vtk_series_free(&ser);

    /* the directory exists but the file name is taken by a directory: fopen fails */
    nm_clear_error();
    fresh_dir(dir, sizeof dir, "taken");
    CHECK(nm_test_system("mkdir -p %s/SIGEP_000.OUT", dir) == 0, "mkdir");
    CHECK(nm_write_sigep(dir, &s.f, 0) == NM_ERR, "SIGEP over a directory succeeded");
    snprintf(path, sizeof path, "%s/SIGEP_000.OUT", dir);
    CHECK(strstr(nm_errmsg(), path) != NULL && strstr(nm_errmsg(), "cannot write"),
          "message: %s", nm_errmsg());
    nm_clear_error();
}

static int same_file(const char *a, const char *b)
{
    size_t la, lb;
    unsigned char *x = read_bytes(a, &la), *y = read_bytes(b, &lb);
    int same = x && y && la == lb && la > 0 && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

NM_TEST(output_byte_identical_twice) {
    static const char *const files[] = { "DISP_005.OUT", "SIGEP_005.OUT", "NodalMass.OUT",
                                         "SupportSize.OUT", "p_000000.vtu", "p_000001.vtu",
                                         "p.pvd", "bin/DISP_005.OUT", "bin/SIGEP_005.OUT" };
    char d[2][512], a[700], b[700], bin[1100];
    double mass[3] = { 1.0 / 3.0, 2e-9, 7.0 }, sup[9] = { 1, 2, 3, 4, 5, 6, 7, 8, 9 };
    field3 s;
    int r;
    size_t k;
    fresh_dir(d[0], sizeof d[0], "twice_a");
    fresh_dir(d[1], sizeof d[1], "twice_b");
    for (r = 0; r < 2; r++) {
        nm_vtk_series ser;
        make_field3(&s, 5, 1e-3);
        snprintf(bin, sizeof bin, "%s/bin", d[r]);
        CHECK(nm_write_disp(d[r], &s.f, 0) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_sigep(d[r], &s.f, 0) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_disp(bin, &s.f, 1) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_sigep(bin, &s.f, 1) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_nodal_mass(d[r], 3, mass) == NM_OK, "%s", nm_errmsg());
        CHECK(nm_write_support_size(d[r], 3, sup) == NM_OK, "%s", nm_errmsg());
        nm_vtk_series_init(&ser, d[r], "p");
        CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
        s.f.time = 2e-3;
        CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
        nm_vtk_series_free(&ser);
    }
    for (k = 0; k < sizeof files / sizeof files[0]; k++) {
        snprintf(a, sizeof a, "%s/%s", d[0], files[k]);
        snprintf(b, sizeof b, "%s/%s", d[1], files[k]);
        CHECK(same_file(a, b), "%s differs between two writes (or is empty)", files[k]);
    }
    /* and a changed value does change the bytes (the comparison can fail) */
    snprintf(a, sizeof a, "%s/p_000000.vtu", d[0]);
    snprintf(b, sizeof b, "%s/p_000001.vtu", d[0]);
    CHECK(!same_file(a, b), "different times gave identical .vtu files");
}

NM_TEST(output_mass_and_support_files) {
    char dir[512], path[600];
    char *text;
    double mass[3] = { 1.0 / 3.0, 2e-9, 7.0 }, sup[9] = { 0.1, 0.2, 0.3, 1, 2, 3, -1, 0, 1e5 };
    int ncol[8], nl, i, k;
    double val[8 * 4];
    fresh_dir(dir, sizeof dir, "out_ms");
    CHECK(nm_write_nodal_mass(dir, 3, mass) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_write_support_size(dir, 3, sup) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/NodalMass.OUT", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (text) {
        nl = parse_table(text, 8, 4, ncol, val);
        CHECK(nl == 3, "NodalMass lines %d", nl);
        for (i = 0; i < nl && i < 3; i++)
            CHECK(ncol[i] == 1 && val[4 * i] == mass[i], "mass row %d", i + 1);
        free(text);
    }
    snprintf(path, sizeof path, "%s/SupportSize.OUT", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (text) {
        nl = parse_table(text, 8, 4, ncol, val);
        CHECK(nl == 3, "SupportSize lines %d", nl);
        for (i = 0; i < nl && i < 3; i++) {
            CHECK(ncol[i] == 3, "support row %d has %d columns", i + 1, ncol[i]);
            for (k = 0; k < 3; k++) CHECK(val[4 * i + k] == sup[3 * i + k], "support %d %d", i, k);
        }
        free(text);
    }
}

NM_TEST(output_model_echo_lists_everything) {
    static const char *const names[] = { "NORDER", "ISPLINE", "IDILA", "CMESH", "DCJP",
        "LSEMI", "LFEMRK", "LGRAV", "LSUPADJ", "LNEW", "LBINARY", "ICONTACT", "IBOXSW",
        "IOUTFREQ", "IDISP", "ISIGEP", "IECHO", "ISUPP", "IMASS", "IFORCE", "IINTEROUT",
        "NUM_GROUP", "NODE_GROUP_ID", "NUM_BODY", "BODY_ID", "FRIC_COEFF", "NUM_MAT",
        "MAT_ID", "TIMS", "GAMMA", "FCURVE", "DCURVE", "G_DIR", "NUM_IDIS", "DISPI",
        "NUM_VEL", "VELI", "* End",
        /* Table 1 and Table 4 names, the AFC set's values */
        "YIELD", "TXETXCR", "PRECRIT", "CONVERT", "IFAIL", "6890", "0.00025",
        /* model summary */
        "number of nodes            = 4", "fixed dofs                 = 2",
        "prescribed non-zero dofs   = 1", "total mass                 = 10" };
    int g1[3] = { 1, 2, 3 }, g2[1] = { 4 };
    nm_group groups[2];
    nm_bodyset bodies[1];
    nm_matset mats[2];
    nm_icset vel[1];
    nm_control c;
    nm_model m;
    double X[12] = { 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3 }, mass[4] = { 1, 2, 3, 4 };
    double vol[4] = { .5, .5, .5, .5 };
    int dof[12] = { 1, 1, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0 };
    int matidx[4] = { 0, 0, 0, 1 }, bodyidx[4] = { 0, 0, 0, 0 };
    char dir[512], path[600];
    char *text;
    size_t k;
    int j;
    memset(&c, 0, sizeof c);
    memset(&m, 0, sizeof m);
    memset(groups, 0, sizeof groups);
    memset(bodies, 0, sizeof bodies);
    memset(mats, 0, sizeof mats);
    memset(vel, 0, sizeof vel);
    snprintf(c.path, sizeof c.path, "made/up/NMAP_Input.dat");
    c.norder = 1; c.ispline = 4; c.idila = 1; c.cmesh = 'H';
    c.dcjp[0] = c.dcjp[1] = c.dcjp[2] = 0.05;
    c.lnew = 1; c.iboxsw = 200; c.ioutfreq = 100; c.idisp = c.isigep = c.iecho = 1;
    groups[0].id = 1; groups[0].type = 1; groups[0].nnode = 3; groups[0].node = g1;
    groups[1].id = 2; groups[1].type = 2; groups[1].nnode = 1; groups[1].node = g2;
    c.ngroup = 2; c.group = groups;
    bodies[0].id = 1; bodies[0].group = 1; bodies[0].scale = 0.75;
    c.nbody = 1; c.body = bodies;
    mats[0].id = 1; mats[0].type = NM_MAT_J2; mats[0].group = 1; mats[0].nparam = 9;
    mats[0].param[4] = 2.9e8;
    mats[1].id = 2; mats[1].type = NM_MAT_AFC_MULTI; mats[1].group = 2; mats[1].nparam = 27;
    for (j = 0; j < 27; j++) mats[1].param[j] = j + 1.0;
    mats[1].param[26] = 6890.0;
    mats[1].param[10] = 0.00025;
    c.nmat = 2; c.mat = mats;
    c.tims[1] = 5e-5; c.tims[2] = 1e-9; c.gamma = 0.5; c.gdir[2] = 1.0;
    vel[0].id = 1; vel[0].group = 1; vel[0].value[0] = 1000.0;
    c.nvel = 1; c.vel = vel;
    m.n = 4; m.X = X; m.mass = mass; m.vol = vol; m.dof = dof; m.mat = matidx;
    m.body = bodyidx; m.nprescribed = 1;

    fresh_dir(dir, sizeof dir, "echo");
    CHECK(nm_write_model_echo(dir, &c, &m) == NM_OK, "%s", nm_errmsg());
    snprintf(path, sizeof path, "%s/NMAP_Model.OUT", dir);
    text = nm_test_read_file(path);
    CHECK(text != NULL, "no %s", path);
    if (!text) return;
    for (k = 0; k < sizeof names / sizeof names[0]; k++)
        CHECK(strstr(text, names[k]) != NULL, "echo lacks '%s'", names[k]);
    CHECK(strstr(text, "YIELD    = 290000000 ") != NULL, "J2 yield not echoed by name");
    free(text);
    /* no model: still an echo of the control data */
    CHECK(nm_write_model_echo(dir, &c, NULL) == NM_OK, "%s", nm_errmsg());
}

NM_TEST(output_pvd_warns_on_time_going_back) {
    char dir[512];
    field3 s;
    nm_vtk_series ser;
    int w0;
    fresh_dir(dir, sizeof dir, "vtk_back");
    nm_vtk_series_init(&ser, dir, "b");
    make_field3(&s, 0, 2.0);
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
    w0 = nm_warn_count();
    s.f.time = 1.0;
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_warn_count() == w0 + 1, "no warning for a time going back");
    CHECK(strstr(nm_last_warning(), "b_000001.vtu") != NULL, "warning: %s", nm_last_warning());
    s.f.time = 3.0;
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_OK, "%s", nm_errmsg());
    CHECK(nm_warn_count() == w0 + 1, "warning for an increasing time");
    CHECK(ser.nfiles == 3, "nfiles %d", ser.nfiles);
    nm_vtk_series_free(&ser);
    /* zero particles: refused (ParaView needs NumberOfPoints > 0), nothing counted */
    nm_vtk_series_init(&ser, dir, "empty");
    s.f.n = 0;
    CHECK(nm_vtk_write_step(&ser, &s.f) == NM_ERR, "0 particles accepted");
    CHECK(ser.nfiles == 0, "nfiles %d", ser.nfiles);
    nm_vtk_series_free(&ser);
    nm_clear_error();
}
