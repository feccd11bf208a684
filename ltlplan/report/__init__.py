"""Outputs of a mission run: report.json, trace.csv, automata, plan, plots and the terminal summary.

* :class:`OutputWriter` / :func:`write_outputs` -- the output folder, written atomically
  (each file to a temporary name, then renamed; ``report.json`` last).
* :func:`report_dict`, :func:`summary_table` -- the report and the per-stage table.
* :func:`write_trace_csv`, :func:`read_trace_csv` -- the sampled run.
* :mod:`ltlplan.report.plots` -- the PNG figures (matplotlib, Agg backend).

Examples
--------
>>> from ltlplan.report import atomic_write_text
>>> callable(atomic_write_text)
True
"""

from .files import OutputWriter, atomic_write_bytes, atomic_write_text, write_outputs
from .summary import report_dict, summary_table
from .trace import read_trace_csv, write_trace_csv

__all__ = ["OutputWriter", "write_outputs", "atomic_write_text", "atomic_write_bytes",
           "report_dict", "summary_table", "write_trace_csv", "read_trace_csv"]
