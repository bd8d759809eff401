"""gallop's Python tools: reading its CSVs, the plots, the tables of results/ and the
independent checks, behind one entry point (`tools/plot COMMAND`, cli.py).

    readers.py    every gallop CSV (sweep, orbit, section, curve, branch, basins), stdlib only
    gallop.py     the binary ($GALLOP, else build/gallop) and the design keys' units
    figure.py     what the figures share: palettes, labels, cell edges, marks, options, saving
    plot_*.py     map, orbit, section, basins, speed (matplotlib)
    summarize_sweep, compliant_table, friction_tables, speed_runs, speed_table, nominal_summary:
                  results/' tables
    lyapunov_check, table_stable_points, check_plane_stress, check_readme_numbers: checks
Each command module has main(argv) -> exit code.
"""
