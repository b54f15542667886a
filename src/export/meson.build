# A state for other programs: VTK for ParaView (docs/figures.md), CSV.
demtrace_sources += files('vtk_export.c', 'vtk_binary.c', 'vtk_series.c', 'csv_state.c')
