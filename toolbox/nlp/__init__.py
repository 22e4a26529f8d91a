"""Stage NLPs built from term objects.

- :mod:`toolbox.nlp.term`: the bases (:class:`~toolbox.nlp.term.Term`, ``CostTerm``, ``ConstraintTerm``,
  ``ParameterSpec``) and :class:`~toolbox.nlp.term.StageInputs`, what a term binds its parameters from;
- :mod:`toolbox.nlp.knot`: :class:`~toolbox.nlp.knot.Knot`, one configuration (q, forces) of a problem and its
  kinematics, where terms put their expressions;
- :mod:`toolbox.nlp.costs`, :mod:`toolbox.nlp.constraints`: the term classes;
- :mod:`toolbox.nlp.registry`: the costs by name (weights, scopes, switch) and the generated term list;
- :mod:`toolbox.nlp.reference`: :class:`~toolbox.nlp.reference.NumericKnot`, the terms' numpy references;
- :mod:`toolbox.nlp.rows`: collision rows chosen by distance (postures and motion segments);
- :mod:`toolbox.nlp.stage`: the list of terms of a stance structure and the builder;
- :mod:`toolbox.nlp.problem`: :class:`~toolbox.nlp.problem.StageProblem`, the assembled NLP;
- :mod:`toolbox.nlp.priorities`: the paper's phase and precedence tables.

Nothing is imported here (CasADi loads with the submodules).
"""
__all__ = ["term", "knot", "costs", "constraints", "registry", "reference", "rows", "stage", "problem", "priorities"]
