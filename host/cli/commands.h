/* Subcommands of tg8a: each takes the arguments after its name (argv[0] is the subcommand) and
 * returns the process exit status: 0 success, 1 a negative verdict (selftest fail), 2 an error. */
#ifndef HOST_CLI_COMMANDS_H
#define HOST_CLI_COMMANDS_H

/** Exit status of a command that failed for bad input, a bad option or an I/O error. */
#define CLI_EXIT_ERROR 2

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} cli_command_t;

int cmd_analyze(int argc, char **argv);
int cmd_log(int argc, char **argv);
int cmd_sim(int argc, char **argv);
int cmd_dump(int argc, char **argv);
int cmd_selftest(int argc, char **argv);
int cmd_db(int argc, char **argv);

#endif
