# metrics.jsonl only.
name: jsonl
