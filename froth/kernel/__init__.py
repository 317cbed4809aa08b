"""The physics: numba steps and their numpy references, topology changes (remeshing, T1),
the protocols relax/shear/oscillate and the stability limits. Imports no language,
interpreter, plot, lark or matplotlib."""
