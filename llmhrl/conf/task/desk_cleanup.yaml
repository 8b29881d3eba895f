# uArm DeskCleanUp: both blocks into the tray (paper: 100 episodes).
defaults:
  - /schema/task/desk_cleanup@_here_
  - _self_
name: desk_cleanup
env: uarm
episodes: 100
