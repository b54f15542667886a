# The peer codes: parameters converted between conventions, LIGGGHTS/LAMMPS
# decks written, their dumps read (docs/peers.md).
demtrace_sources += files('convert.c', 'deck.c', 'deck_dialects.c', 'dump_read.c')
