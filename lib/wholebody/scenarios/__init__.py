"""One module per paper figure: each returns a configured problem (robot, environment,
constraints, costs) and what its figure draws. Notebooks and the command line call these;
they hold no planning logic of their own."""
