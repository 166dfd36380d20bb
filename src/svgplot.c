#include "svgplot.h"
#include "error.h"
int nm_svgplot_main(int argc, char **argv) { (void)argc; (void)argv; return NM_EXIT_INPUT; }
