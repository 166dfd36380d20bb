#include "compare.h"
#include "error.h"
int nm_compare_main(int argc, char **argv) { (void)argc; (void)argv; return NM_EXIT_INPUT; }
