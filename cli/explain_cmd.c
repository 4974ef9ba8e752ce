/* explain_cmd.c - `uvtrace explain` (in progress). */
#include "cli.h"

int cli_explain_main(int argc, char **argv)
{
    cli_explain_args ea;
    int rc;
    if ((rc = cli_explain_parse(argc, argv, &ea)) >= 0) return rc;
    cli_error("explain: not yet");
    return CLI_EXIT_FAIL;
}
