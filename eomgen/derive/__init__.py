"""Formulations (eomgen.derive.forms: each a pure function Model → Equations) and the
symbolic engine they share (engine, trig, cost). This package's own import loads nothing, so
that the engine modules, which the model layer below uses, can be imported before the
formulations, which use the model."""
