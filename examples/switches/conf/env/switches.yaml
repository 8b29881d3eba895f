# Switches (examples/switches/switches.py): a corridor with three switches to press in the goal's order.
name: switches
plugin: switches      # the module that registers the task, its skills and prior=rule
skill_budget: 12      # primitive steps a skill may take
max_decisions: 6      # high-level decisions per episode
time_obs: false
game:                 # keyword arguments of SwitchesEnv
  length: 9
  max_steps: 60
prompt:               # the question an LLM prior (prior=smollm, openai, ...) is asked
  preamble: >-
    You are an agent in a corridor with switches, with skills such as {skills}... Answer each
    question with one word: Yes or No.
  listed_skills: 3
  examples:
    - {goal: "press the red switch then the blue switch", traj: "", skill: "press red switch", answer: "Yes"}
    - {goal: "press the red switch then the blue switch", traj: "press red switch", skill: "press green switch", answer: "No"}
  batched_instruction: >-
    Answer each of the {n} questions below with one line "<number>. Yes" or "<number>. No",
    in order, and nothing else.
