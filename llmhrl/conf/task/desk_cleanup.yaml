# uArm DeskCleanUp: both blocks into the tray (paper: 100 episodes).
name: desk_cleanup
env: uarm
episodes: 100
