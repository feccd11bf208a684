"""Lark grammars of ltlplan, shipped inside the wheel as ``ltlplan.grammar``.

The files live in the top-level ``grammar/`` folder of the source tree and are
installed as package data; load them with :func:`importlib.resources.files`.
"""
