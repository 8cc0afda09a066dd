# D1 then D2 (rule 02:14), one at a time
P=reports/curriculum_s51/policy_g8N_level_14.73M.pt
SW='cell.seat_offsets.pin=[0.075,0.075] cell.seat_offsets.cradle=[-0.075,-0.075] eval.trials=200'
bash runs/s53/eval.sh $P D1_swap_seen $SW > runs/s53/D1.log 2>&1
bash runs/s53/eval_unseen.sh $P D2_swap_unseen $SW > runs/s53/D2.log 2>&1
