"""Numbers from the symbolic model: integrator settings, backends, one evaluator, metrics.

- :mod:`~sepcasadi.runtime.settings`: :class:`IntegratorSettings`, the one
  settings object of ``simulate`` and the evaluator;
- :mod:`~sepcasadi.runtime.simulate`: one run at a parameter vector -> a
  :class:`Trajectory` (every state and output on the output grid);
- :mod:`~sepcasadi.runtime.evaluator`: chosen parameters -> chosen outputs'
  histories, point values, metric values and gradients (CVODES
  sensitivities), on CasADi's VM or on compiled C;
- :mod:`~sepcasadi.runtime.compiled`: the DAE in integrator form (the one
  builder) and the compiled backend; :mod:`~sepcasadi.runtime.compiler`: the
  C compiler and the verified on-disk cache;
  :mod:`~sepcasadi.runtime.dopri5`: ``simulate``'s Dormand-Prince 5(4) in
  generated C (``simulation.integrator: dopri5``);
- :mod:`~sepcasadi.runtime.metrics`: the clearance metrics (the window
  metric; the protocol another metric implements) and the stable summary;
- :mod:`~sepcasadi.runtime.output_names`: which outputs are the clearances;
- :mod:`~sepcasadi.runtime.progress`: how long work reports progress.

The runtime knows nothing of solvers or studies.
"""
