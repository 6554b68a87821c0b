"""``furscene bench``: frame time against error. Plans (:mod:`.plans`), the run (:mod:`.runner`),
fits and tables (:mod:`.summary`), figures (:mod:`.plots`)."""
from .plans import (BLURS, BUNNY_PATH, LAYERS, NAIVE, NAIVE_FIXED, REFERENCE_LAYERS, REFERENCE_SUPERSAMPLE, SILHOUETTES, Config,
                    Plan, plan_full, plan_quick, plan_tiny)
from .plots import pareto_front, plot_convergence, plot_pareto, plot_scaling
from .runner import finish, require_extras, run, run_bench
from .summary import format_summary, format_table, summarize

__all__ = ["Config", "Plan", "plan_quick", "plan_full", "plan_tiny", "run", "finish", "run_bench", "require_extras",
           "format_table", "format_summary", "summarize", "pareto_front", "plot_pareto", "plot_scaling",
           "plot_convergence", "BUNNY_PATH", "REFERENCE_LAYERS", "REFERENCE_SUPERSAMPLE", "LAYERS", "NAIVE", "NAIVE_FIXED",
           "SILHOUETTES", "BLURS"]
