"""C code generation of the separation model, compiled and verified.

Modules, one concern each:

- :mod:`~sepcasadi.codegen.functions`: the CasADi Functions that are exported
  (right-hand side, outputs, Jacobians, one RK4 step, a whole trajectory);
- :mod:`~sepcasadi.codegen.fixed_step`: the fixed-step scheme and its step size;
- :mod:`~sepcasadi.codegen.header`: the documenting header, parameter files;
- :mod:`~sepcasadi.codegen.templates`: the C convenience API, example and Makefile;
- :mod:`~sepcasadi.codegen.compiler`: finding the compiler, compiling, the disk cache;
- :mod:`~sepcasadi.codegen.verify`: compiled code against the symbolic Functions;
- :mod:`~sepcasadi.codegen.compiled_dae`: CVODES on a compiled right-hand side;
- :mod:`~sepcasadi.codegen.command`: ``sepcasadi codegen``.
"""
