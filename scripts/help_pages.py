#!/usr/bin/python3
"""The installed documentation of the demtrace command, made at build time
from its own --help texts so that it cannot drift from them (src/cli/meson.build):

    help_pages.py names src/cli/main.c                 the commands, one a line
    help_pages.py man DEMTRACE OUTDIR COMMAND...        demtrace.1, demtrace-COMMAND.1
    help_pages.py completion DEMTRACE OUTFILE           the bash completion

`names` reads the command table of main.c (meson needs the man pages'
names before the command is built); `man` fails when the built command
lists other commands than it was given, so the two cannot disagree either.
The pages are roff written directly: a usage text's lines that start with
spaces (options, examples) stay as they are (.nf), the others are filled.
"""
import re
import subprocess
import sys

OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def table_names(main_c):
    """The names in main.c's `commands[] = {...};` table, in its order."""
    text = open(main_c).read()
    table = text[text.index("commands[] = {"):]
    table = table[:table.index("\n};")]
    return re.findall(r'^\s*\{"([a-z]+)", "', table, re.M)


def help_text(demtrace, *words):
    return subprocess.run([demtrace, *words, "--help"], capture_output=True, text=True, check=True).stdout


def listed_commands(demtrace):
    """{name: summary} from `demtrace --help`'s "commands:" block."""
    text = help_text(demtrace)
    block = text[text.index("commands:\n") + len("commands:\n"):].split("\n\n", 1)[0]
    return dict(line.strip().split(None, 1) for line in block.splitlines())


def roff(text):
    """Text safe in roff: backslashes, and a line may not start with . or '."""
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return re.sub(r"^([.'])", r"\\&\1", text, flags=re.M)


def body(text):
    """A usage text after its usage lines as roff: its paragraphs; indented
    lines verbatim, a line ending in ":" alone (`example:`) as a section."""
    out = []
    for paragraph in text.strip("\n").split("\n\n"):
        lines = paragraph.splitlines()
        if len(lines) > 1 and lines[0].endswith(":") and not lines[0].startswith(" "):
            out.append(f".SH {roff(lines[0][:-1].upper())}")
            lines = lines[1:]
        else:
            out.append(".PP")
        verbatim = False
        for line in lines:
            indented = line.startswith(" ")
            if indented != verbatim:
                out.append(".nf" if indented else ".fi")
                verbatim = indented
            out.append(roff(line))
        if verbatim:
            out.append(".fi")
    return "\n".join(out)


def page(name, summary, version, usage):
    """One man page; `usage` is a --help text ("usage: ...\\n\\n...")."""
    synopsis, _, rest = usage.partition("\n\n")
    synopsis_lines = [re.sub(r"^(usage:)?\s+", "", line) for line in synopsis.splitlines()]
    see = "" if name == "demtrace" else ".SH SEE ALSO\n.BR demtrace (1)\n"
    return (f'.TH {name.upper()} 1 "" "{roff(version)}" "demtrace manual"\n'
            f".SH NAME\n{roff(name)} \\- {roff(summary)}\n"
            ".SH SYNOPSIS\n.nf\n" + "\n".join(roff(line) for line in synopsis_lines) + "\n.fi\n"
            ".SH DESCRIPTION\n" + body(rest) + "\n" + see)


def write_man(demtrace, outdir, names):
    commands = listed_commands(demtrace)
    if list(commands) != names:
        sys.exit(f"help_pages: demtrace --help lists {list(commands)}, main.c's table {names}")
    version = subprocess.run([demtrace, "--version"], capture_output=True, text=True,
                             check=True).stdout.splitlines()[0]
    pages = {"demtrace": page("demtrace", "a deterministic DEM engine and the tools around its traces",
                              version, help_text(demtrace))}
    for name, summary in commands.items():
        pages[f"demtrace-{name}"] = page(f"demtrace-{name}", summary, version, help_text(demtrace, name))
    for name, text in pages.items():
        with open(f"{outdir}/{name}.1", "w") as f:
            f.write(text)


COMPLETION = """\
# bash completion of demtrace, made from its --help texts (scripts/help_pages.py)
_demtrace() {
    local word=${COMP_WORDS[COMP_CWORD]} options
    if [ "$COMP_CWORD" -eq 1 ]; then
        COMPREPLY=($(compgen -W "%(commands)s --help --version" -- "$word"))
        return
    fi
    case ${COMP_WORDS[1]} in
%(cases)s
    esac
    # options after "-"; otherwise the shell's file names (complete -o default)
    if [[ $word == -* ]]; then
        COMPREPLY=($(compgen -W "$options --help" -- "$word"))
    fi
}
complete -o default -F _demtrace demtrace
"""


def write_completion(demtrace, outfile):
    commands = listed_commands(demtrace)
    cases = []
    for name in commands:
        options = sorted(set(OPTION.findall(help_text(demtrace, name))) - {"--help"})
        cases.append(f'        {name}) options="{" ".join(options)}" ;;')
    with open(outfile, "w") as f:
        f.write(COMPLETION % {"commands": " ".join(commands), "cases": "\n".join(cases)})


def main(argv):
    if argv[:1] == ["names"] and len(argv) == 2:
        print("\n".join(table_names(argv[1])))
    elif argv[:1] == ["man"] and len(argv) >= 3:
        write_man(argv[1], argv[2], argv[3:])
    elif argv[:1] == ["completion"] and len(argv) == 3:
        write_completion(argv[1], argv[2])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
