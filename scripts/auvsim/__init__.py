"""Python tooling for the AUV heading co-simulation FMUs.

Modules (one job each):

* :mod:`auvsim.paths`     - repository, build and results locations;
* :mod:`auvsim.slave`     - one FMI 2.0 co-simulation instance, typed access by name;
* :mod:`auvsim.angles`    - the heading wrap and the smallest signed angle;
* :mod:`auvsim.profiles`  - heading reference profiles and sea-state schedules;
* :mod:`auvsim.connection_map` - a vendor plant's variables, units and heading convention;
* :mod:`auvsim.check_connection_map` - CLI: check a connection map against an FMU (and run it);
* :mod:`auvsim.cosim`     - the fixed-step Gauss-Seidel master and its result object;
* :mod:`auvsim.metrics`   - the heading-control metrics (pure numpy);
* :mod:`auvsim.scenarios` - experiment builders (e.g. the disturbance-free step);
* :mod:`auvsim.plotting`  - figures (matplotlib Agg);
* :mod:`auvsim.step_demo` - CLI: PID heading step, metrics and ``results/step_pid.png``.

``scripts/setup.sh`` installs the package editable into ``.venv``
(``pyproject.toml``); its command lines are :mod:`auvsim.cli` (also as the
``auvsim-*`` commands) and ``scripts/<name>.py``.
"""
