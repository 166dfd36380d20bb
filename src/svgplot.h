/* svgplot.h - the project's own small SVG writer for work-precision diagrams (error
 * against wall time, log-log, one line per series), and `nmap plot`. */
#ifndef NM_SVGPLOT_H
#define NM_SVGPLOT_H

#include <stdio.h>

typedef struct {
    const char *name;    /* legend text */
    int n;
    const double *x, *y; /* [n] points (positive: log axes) */
    const char *const *label;   /* [n] text beside each point, or NULL */
} nm_svg_series;

/* Write a log-log diagram with the series to f.  NM_ERR when no point is positive. */
int nm_svg_loglog(FILE *f, const char *title, const char *xlabel, const char *ylabel,
                  const nm_svg_series *s, int ns);

/* nmap plot RESULTS.csv --plot NAME -o FILE.svg [--title T] [--ylabel L] */
int nm_svgplot_main(int argc, char **argv);

#endif
