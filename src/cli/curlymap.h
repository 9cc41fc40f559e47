/* The `coil curlymap` command (src/cli/curlymap.c). */
#ifndef COIL_CLI_CURLYMAP_H
#define COIL_CLI_CURLYMAP_H

/* argv[1] is "curlymap". Returns the exit status: 0, 1 (a file could not be
 * written) or 2 (bad options or parameters). */
int coil_cli_curlymap(int argc, char **argv);

#endif
