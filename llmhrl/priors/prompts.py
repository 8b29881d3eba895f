"""The paper's question format (Appendix "Prompt Design").

::

    Goal: <l_goal_inst>
    So far: <l_traj>
    Question: Should I <l_skill>?
    Answer:
"""

TEMPLATE_VERSION = "paper-v1"


def question(goal: str, traj: str, skill: str) -> str:
    """One yes/no question in the appendix's format."""
    return f"Goal: {goal}\nSo far: {traj}\nQuestion: Should I {skill}?\nAnswer:"
