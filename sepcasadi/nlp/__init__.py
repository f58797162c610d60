"""Worst-case search of an uncertainty box by NLP (IPOPT).

Layers, each testable on its own:

- :mod:`~sepcasadi.nlp.box`: the uncertainty box (names, bounds, corners,
  space-filling samples) read from a problem's ``uncertainty`` section;
- :mod:`~sepcasadi.nlp.shooting`: CasADi Functions of the box's parameters
  (single shooting through CVODES with its sensitivities): the clearance at
  one output time, and the clearances on the output grid;
- :mod:`~sepcasadi.nlp.compiled`: the same on compiled C
  (``simulation.compiled: true``);
- :mod:`~sepcasadi.nlp.formulation`: a family of smooth "entries" whose
  minimum is the metric, and the IPOPT problem that minimises one entry
  (built without being solved);
- :mod:`~sepcasadi.nlp.multistart`: the active-entry search from one start
  and the multistart driver;
- :mod:`~sepcasadi.nlp.margin`: the robustness margin by bisection, and
  :mod:`~sepcasadi.nlp.margin_search`: its cheap and trusted probes.
"""
