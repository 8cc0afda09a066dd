# after G8L2 stops: its last checkpoint's probes, two streams side by side
cd /work/main
cp runs/train/s49_G8L2_seed0/checkpoints/last.pt runs/s49/G8L2_last.pt
( SHAFT=1 bash runs/s49/probes.sh shaft_G8L2 runs/s49/G8L2_last.pt "1.15" cell.tool_tilt=level
  bash runs/s49/probes.sh G8L2 runs/s49/G8L2_last.pt "1.25" cell.tool_tilt=level ) &
( bash runs/s49/probes.sh G8L2 runs/s49/G8L2_last.pt "1.15" cell.tool_tilt=level ) &
wait
echo done
