/* prepro.h - the preprocessor (the manual's NMAP_PREPRO): meshes (Patran neutral, Gmsh
 * .msh 2.2/4.1) or built-in shapes plus NMAP_Input.dat -> every NMAP model file.
 * Entry point of "nmap prepro ..." (see nm_prepro_usage). */
#ifndef NM_PREPRO_H
#define NM_PREPRO_H

int nm_prepro_main(int argc, char **argv);   /* argv[0] is "prepro"; returns exit status */
void nm_prepro_usage(void);

#endif
