"""Analysis: metrics.jsonl / eval.json -> summary tables (figures come with the sweeps issue)."""
