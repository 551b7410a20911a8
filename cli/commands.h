/* commands.h - the subcommands of the displace tool. Each takes main's argv
 * (argv[1] is its own name) and returns the exit status. */
#ifndef DSP_CLI_COMMANDS_H
#define DSP_CLI_COMMANDS_H

int cmd_render(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_animate(int argc, char **argv);
int cmd_bake(int argc, char **argv);
int cmd_view(int argc, char **argv);   /* without SDL2 at build time: a clear refusal */

#endif
