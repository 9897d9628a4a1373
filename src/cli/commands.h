/* CLI subcommands: each takes the arguments after its name and returns the exit status. */
#ifndef IH_CLI_COMMANDS_H
#define IH_CLI_COMMANDS_H

int cmd_size(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_props(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_batch(int argc, char **argv, const char *self);

#endif
