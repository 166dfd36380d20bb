/* svgplot.c - the project's own small SVG writer (svgplot.h): log-log work-precision
 * diagrams, error against wall time, one polyline with markers per series, decade grid,
 * legend; and `nmap plot RESULTS.csv --plot NAME -o FILE.svg`, which draws the rows of
 * `nmap verify`'s results.csv whose plot column is NAME, one line per series column,
 * each series ordered by wall time.  Plain text SVG 1.1, no script, no external font.
 * May call: mem, error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "svgplot.h"

#define W 680.0
#define H0 460.0     /* height without the legend rows below the plot */
#define ML 78.0      /* margins: left, right, top, bottom */
#define MR 24.0
#define MT 44.0
#define MB 58.0

static const char *palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"};
static const char *markers[] = {"circle", "square", "triangle", "diamond", "circle", "square"};

static void xml_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else if (*s == '"') fputs("&quot;", f);
        else fputc(*s, f);
    }
}

static void marker(FILE *f, const char *kind, double x, double y, const char *color)
{
    if (strcmp(kind, "square") == 0)
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"8\" height=\"8\" fill=\"%s\"/>\n", x - 4, y - 4, color);
    else if (strcmp(kind, "triangle") == 0)
        fprintf(f, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"%s\"/>\n", x, y - 5, x - 5, y + 4, x + 5,
                y + 4, color);
    else if (strcmp(kind, "diamond") == 0)
        fprintf(f, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"%s\"/>\n", x, y - 5, x + 5, y,
                x, y + 5, x - 5, y, color);
    else
        fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"%s\"/>\n", x, y, color);
}

/* Decade range [lo, hi] (log10) covering the positive values, at least one decade. */
static void decades(double vmin, double vmax, double *lo, double *hi)
{
    *lo = floor(log10(vmin));
    *hi = ceil(log10(vmax));
    if (*hi - *lo < 1.0) *hi = *lo + 1.0;
}

static void tick_label(char *b, size_t cap, double e)
{
    int k = (int)e;
    if (k >= -2 && k <= 3) snprintf(b, cap, "%g", pow(10.0, k));
    else snprintf(b, cap, "1e%d", k);
}

int nm_svg_loglog(FILE *f, const char *title, const char *xlabel, const char *ylabel, const nm_svg_series *s, int ns)
{
    double H = H0 + 20.0 * ns + 8.0;   /* the legend goes under the x label */
    double xmin = HUGE_VAL, xmax = 0.0, ymin = HUGE_VAL, ymax = 0.0, x0, x1, y0, y1, pw = W - ML - MR, ph = H0 - MT - MB;
    int i, k, e, m, npos = 0;
    char b[64];
    for (i = 0; i < ns; i++)
        for (k = 0; k < s[i].n; k++)
            if (s[i].x[k] > 0.0 && s[i].y[k] > 0.0) {
                npos++;
                if (s[i].x[k] < xmin) xmin = s[i].x[k];
                if (s[i].x[k] > xmax) xmax = s[i].x[k];
                if (s[i].y[k] < ymin) ymin = s[i].y[k];
                if (s[i].y[k] > ymax) ymax = s[i].y[k];
            }
    if (npos == 0) return nm_fail(NULL, 0, "plot '%s': no point with positive x and y", title);
    decades(xmin, xmax * 2.0, &x0, &x1);   /* room for the point labels on the right */
    decades(ymin, ymax, &y0, &y1);
#define PX(v) (ML + (log10(v) - x0) / (x1 - x0) * pw)
#define PY(v) (MT + ph - (log10(v) - y0) / (y1 - y0) * ph)
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%.0f\" height=\"%.0f\" "
               "viewBox=\"0 0 %.0f %.0f\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"13\">\n",
               W, H, W, H);
    fprintf(f, "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
    fprintf(f, "<text x=\"%.1f\" y=\"24\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">", ML + pw / 2);
    xml_text(f, title);
    fprintf(f, "</text>\n");
    /* grid: decades solid, 2..9 light */
    for (e = (int)x0; e <= (int)x1; e++)
        for (m = 1; m <= 9; m++) {
            double v = m * pow(10.0, e), px;
            if (log10(v) > x1 + 1e-9) break;
            px = PX(v);
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"1\"/>\n", px,
                    MT, px, MT + ph, m == 1 ? "#bbbbbb" : "#eeeeee");
            if (m == 1) {
                tick_label(b, sizeof b, e);
                fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n", px, MT + ph + 18, b);
            }
        }
    for (e = (int)y0; e <= (int)y1; e++)
        for (m = 1; m <= 9; m++) {
            double v = m * pow(10.0, e), py;
            if (log10(v) > y1 + 1e-9) break;
            py = PY(v);
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"1\"/>\n", ML,
                    py, ML + pw, py, m == 1 ? "#bbbbbb" : "#eeeeee");
            if (m == 1) {
                tick_label(b, sizeof b, e);
                fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%s</text>\n", ML - 6, py + 4, b);
            }
        }
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n", ML, MT, pw, ph);
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", ML + pw / 2, H0 - 14);
    xml_text(f, xlabel);
    fprintf(f, "</text>\n<text transform=\"translate(18 %.1f) rotate(-90)\" text-anchor=\"middle\">", MT + ph / 2);
    xml_text(f, ylabel);
    fprintf(f, "</text>\n");
    /* series */
    for (i = 0; i < ns; i++) {
        const char *c = palette[i % 6];
        fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"", c);
        for (k = 0; k < s[i].n; k++)
            if (s[i].x[k] > 0.0 && s[i].y[k] > 0.0) fprintf(f, "%.1f,%.1f ", PX(s[i].x[k]), PY(s[i].y[k]));
        fprintf(f, "\"/>\n");
        for (k = 0; k < s[i].n; k++)
            if (s[i].x[k] > 0.0 && s[i].y[k] > 0.0) {
                marker(f, markers[i % 6], PX(s[i].x[k]), PY(s[i].y[k]), c);
                if (s[i].label && s[i].label[k] && s[i].label[k][0]) {
                    /* above the point: right of it for even series, left for odd ones (two
                     * lines close together keep their labels apart), left near the right edge */
                    int left = (i % 2) || PX(s[i].x[k]) > ML + 0.85 * pw;
                    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\" fill=\"%s\"%s>",
                            PX(s[i].x[k]) + (left ? -7 : 7), PY(s[i].y[k]) - 7, c, left ? " text-anchor=\"end\"" : "");
                    xml_text(f, s[i].label[k]);
                    fprintf(f, "</text>\n");
                }
            }
    }
    /* legend, under the x label, one row per series */
    for (i = 0; i < ns; i++) {
        double lx = ML + 10, yy = H0 + 4 + 20.0 * i;
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2\"/>\n", lx, yy,
                lx + 26, yy, palette[i % 6]);
        marker(f, markers[i % 6], lx + 13, yy, palette[i % 6]);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\">", lx + 34, yy + 4);
        xml_text(f, s[i].name);
        fprintf(f, "</text>\n");
    }
    fprintf(f, "</svg>\n");
#undef PX
#undef PY
    return ferror(f) ? nm_fail(NULL, 0, "cannot write (write error)") : NM_OK;
}

/* ------------------------------------------------------------------ nmap plot */

#define MAXSER 6
#define MAXPT 64

typedef struct {
    char name[128];
    int n;
    double x[MAXPT], y[MAXPT];
    char lab[MAXPT][24];
    const char *labp[MAXPT];
} series_buf;

/* The resolution part of a case name: "h = 0.01" of wavebar_lag_h0.01_1T, "NR 5" of
 * taylor_lag_nr5_height; "" when there is none. */
static void point_label(const char *name, char *out, size_t cap)
{
    const char *p = name;
    out[0] = '\0';
    for (; *p; p++) {
        if (p[0] == '_' && p[1] == 'h' && p[2] >= '0' && p[2] <= '9') {
            size_t n = strcspn(p + 2, "_");
            snprintf(out, cap, "h = %.*s", (int)(n < cap - 5 ? n : cap - 5), p + 2);
            return;
        }
        if (p[0] == '_' && p[1] == 'n' && p[2] == 'r' && p[3] >= '0' && p[3] <= '9') {
            snprintf(out, cap, "NR %d", atoi(p + 3));
            return;
        }
    }
}

static int split_csv(char *line, char **f, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        f[n++] = p;
        p = strchr(p, ',');
        if (!p) break;
        *p++ = '\0';
    }
    return n;
}

static void sort_by_x(series_buf *s)
{
    int i, j;
    for (i = 1; i < s->n; i++)
        for (j = i; j > 0 && s->x[j] < s->x[j - 1]; j--) {
            double tx = s->x[j], ty = s->y[j];
            char tl[24];
            memcpy(tl, s->lab[j], sizeof tl);
            memcpy(s->lab[j], s->lab[j - 1], sizeof tl);
            memcpy(s->lab[j - 1], tl, sizeof tl);
            s->x[j] = s->x[j - 1], s->y[j] = s->y[j - 1];
            s->x[j - 1] = tx, s->y[j - 1] = ty;
        }
}

int nm_svgplot_main(int argc, char **argv)
{
    const char *csv = NULL, *plot = NULL, *out = NULL, *title = NULL, *ylabel = "error";
    char line[2048];
    series_buf *sb;
    nm_svg_series ss[MAXSER];
    FILE *f;
    int i, k, ns = 0, lineno = 0, rc;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            printf("usage: nmap plot RESULTS.csv --plot NAME -o FILE.svg [--title T] [--ylabel L]\n"
                   "Work-precision diagram (error against wall time, log-log) of the rows of nmap verify's\n"
                   "results.csv whose plot column is NAME, one line per series.\n");
            return NM_EXIT_OK;
        } else if (strcmp(argv[i], "--plot") == 0 && i + 1 < argc) plot = argv[++i];
        else if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) out = argv[++i];
        else if (strcmp(argv[i], "--title") == 0 && i + 1 < argc) title = argv[++i];
        else if (strcmp(argv[i], "--ylabel") == 0 && i + 1 < argc) ylabel = argv[++i];
        else if (argv[i][0] != '-' && !csv) csv = argv[i];
        else {
            fprintf(stderr, "error: plot: unexpected argument '%s' (see nmap plot --help)\n", argv[i]);
            return NM_EXIT_INPUT;
        }
    }
    if (!csv || !plot || !out) {
        fprintf(stderr, "error: plot: needs RESULTS.csv, --plot NAME and -o FILE.svg\n");
        return NM_EXIT_INPUT;
    }
    f = fopen(csv, "r");
    if (!f) {
        fprintf(stderr, "error: plot: %s: cannot open\n", csv);
        return NM_EXIT_INPUT;
    }
    sb = nm_alloc(MAXSER, sizeof *sb, "plot series");
    while (fgets(line, sizeof line, f)) {
        char *fld[8];
        int n;
        lineno++;
        line[strcspn(line, "\r\n")] = '\0';
        if (lineno == 1) continue;   /* header */
        n = split_csv(line, fld, 8);
        if (n < 7) {
            fprintf(stderr, "error: plot: %s:%d: expected at least 7 comma-separated fields, found %d\n", csv, lineno, n);
            fclose(f);
            nm_free(sb);
            return NM_EXIT_INPUT;
        }
        if (strcmp(fld[1], plot) != 0) continue;
        for (k = 0; k < ns && strcmp(sb[k].name, fld[2]) != 0; k++) {}
        if (k == ns) {
            if (ns == MAXSER) continue;
            snprintf(sb[ns++].name, sizeof sb[0].name, "%s", fld[2]);
        }
        if (sb[k].n < MAXPT) {
            sb[k].x[sb[k].n] = atof(fld[5]);
            sb[k].y[sb[k].n] = atof(fld[3]);
            point_label(fld[0], sb[k].lab[sb[k].n], sizeof sb[k].lab[0]);
            sb[k].n++;
        }
    }
    fclose(f);
    for (i = 0; i < ns; i++) {
        sort_by_x(&sb[i]);
        ss[i].name = sb[i].name;
        ss[i].n = sb[i].n;
        ss[i].x = sb[i].x;
        ss[i].y = sb[i].y;
        for (k = 0; k < sb[i].n; k++) sb[i].labp[k] = sb[i].lab[k];
        ss[i].label = sb[i].labp;
    }
    f = fopen(out, "w");
    if (!f) {
        fprintf(stderr, "error: plot: %s: cannot write\n", out);
        nm_free(sb);
        return NM_EXIT_IO;
    }
    rc = nm_svg_loglog(f, title ? title : plot, "wall time [s]", ylabel, ss, ns);
    if (fclose(f) != 0 && rc == NM_OK) rc = nm_fail(out, 0, "cannot write (write error)");
    nm_free(sb);
    if (rc != NM_OK) {
        fprintf(stderr, "error: plot: %s\n", nm_errmsg());
        return nm_error_is_io() ? NM_EXIT_IO : NM_EXIT_INPUT;
    }
    printf("plot: %d series from %s -> %s\n", ns, csv, out);
    return NM_EXIT_OK;
}
