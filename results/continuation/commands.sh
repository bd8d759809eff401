#!/bin/sh
# results/continuation/: every file here is one of these gallop commands (README.md).
# Run from this folder with g the binary: g=../../build/gallop sh commands.sh
set -e
: "${g:?set g to the gallop binary}"
# The thesis' Paper I model (the tool's default design is the device).
cfg="${cfg:-../../studies/designs/thesis_paper1.toml}"
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.01130310173005:29.011302477053164 --orbit 1/5810 --quiet --force \
    --json --out single_e0.3_foot0_down.csv > single_e0.3_foot0_down.json
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.01130310173005:29.01130372640694 --orbit 1/5810 --quiet --force \
    --json --out single_e0.3_foot0_up.csv > single_e0.3_foot0_up.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.01130310173005 \
    --set init.height=5.1151580644182425e-09 --set init.velocity=0.9338216581981507 \
    --set init.phase=1.5718114859256702 --json > single_e0.3_foot0_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.011303976277695 \
    --set init.height=5.1151580644182425e-09 --set init.velocity=0.9338216581981507 \
    --set init.phase=1.5718114859256702 --json > single_e0.3_foot0_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.013316145384543:29.01331537559785 --orbit 1/5234 --quiet --force \
    --json --out single_e0.3_foot1_down.csv > single_e0.3_foot1_down.json
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.013316145384543:29.01331691517124 --orbit 1/5234 --quiet --force \
    --json --out single_e0.3_foot1_up.csv > single_e0.3_foot1_up.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.013316145384543 \
    --set init.height=4.6321797545843184e-09 --set init.velocity=0.841243120402833 \
    --set init.phase=4.713383509038752 --json > single_e0.3_foot1_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.01331722308592 \
    --set init.height=4.6321797545843184e-09 --set init.velocity=0.841243120402833 \
    --set init.phase=4.713383509038752 --json > single_e0.3_foot1_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.009341392441044:29.009340968599904 --orbit 1/12513 --quiet --force \
    --json --out single_e0.6_foot0_down.csv > single_e0.6_foot0_down.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.009341392441044:29.009341816282184 --orbit 1/12513 --quiet --force \
    --json --out single_e0.6_foot0_up.csv > single_e0.6_foot0_up.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.009341392441044 \
    --set init.height=1.0692749607919015e-08 --set init.velocity=2.011172246465543 \
    --set init.phase=1.571795136998248 --json > single_e0.6_foot0_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.00934198581864 \
    --set init.height=1.0692749607919015e-08 --set init.velocity=2.011172246465543 \
    --set init.phase=1.571795136998248 --json > single_e0.6_foot0_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.01272217735477:29.012721655081755 --orbit 1/11273 --quiet --force \
    --json --out single_e0.6_foot1_down.csv > single_e0.6_foot1_down.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.01272217735477:29.012722699627787 --orbit 1/11273 --quiet --force \
    --json --out single_e0.6_foot1_up.csv > single_e0.6_foot1_up.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.01272217735477 \
    --set init.height=9.652980420110654e-09 --set init.velocity=1.8118712276006217 \
    --set init.phase=4.713365346655137 --json > single_e0.6_foot1_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.012722908536993 \
    --set init.height=9.652980420110654e-09 --set init.velocity=1.8118712276006217 \
    --set init.phase=4.713365346655137 --json > single_e0.6_foot1_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.009951471659488:29.009951094140476 --orbit 1/59438 --quiet --force \
    --json --out single_e0.9_foot0_down.csv > single_e0.9_foot0_down.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.009951471659488:29.0099518491785 --orbit 1/59438 --quiet --force \
    --json --out single_e0.9_foot0_up.csv > single_e0.9_foot0_up.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.009951471659488 \
    --set init.height=5.002825181919095e-08 --set init.velocity=9.553269270849754 \
    --set init.phase=1.5717908289590266 --json > single_e0.9_foot0_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.009952000186104 \
    --set init.height=5.002825181919095e-08 --set init.velocity=9.553269270849754 \
    --set init.phase=1.5717908289590266 --json > single_e0.9_foot0_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.01014851899851:29.01014805375431 --orbit 1/53542 --quiet --force \
    --json --out single_e0.9_foot1_down.csv > single_e0.9_foot1_down.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.01014851899851:29.010148984242708 --orbit 1/53542 --quiet --force \
    --json --out single_e0.9_foot1_up.csv > single_e0.9_foot1_up.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.01014851899851 \
    --set init.height=4.508445890686784e-08 --set init.velocity=8.605625071472677 \
    --set init.phase=4.713360594998206 --json > single_e0.9_foot1_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.010149170340387 \
    --set init.height=4.508445890686784e-08 --set init.velocity=8.605625071472677 \
    --set init.phase=4.713360594998206 --json > single_e0.9_foot1_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.91331601720221:29.913316014580968 --orbit 2/11387 \
    --guess 0:1.570783090305081:0.9408133558438664 --max-steps 40 --quiet --force --json \
    --out alternating_e0.3_down.csv > alternating_e0.3_down.json
$g continue --config "$cfg" --set contact.restitution=0.3 \
    --vary drive.voltage=29.91331601720221:29.91331601982345 --orbit 2/11387 \
    --guess 0:1.570783090305081:0.9408133558438664 --max-steps 40 --quiet --force --json \
    --out alternating_e0.3_up.csv > alternating_e0.3_up.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.91331601720221 \
    --set init.height=5.082398344656973e-09 --set init.velocity=0.9408133046829917 \
    --set init.phase=1.571783090305081 --json > alternating_e0.3_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.3 --set drive.voltage=29.913316014206004 \
    --set init.height=5.082398344656973e-09 --set init.velocity=0.9408133046829917 \
    --set init.phase=1.571783090305081 --json > alternating_e0.3_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.632974508867914:29.632974506020464 --orbit 2/24296 \
    --guess 0:1.5707744111706539:1.9779822633625344 --max-steps 40 --quiet --force --json \
    --out alternating_e0.6_down.csv > alternating_e0.6_down.json
$g continue --config "$cfg" --set contact.restitution=0.6 \
    --vary drive.voltage=29.632974508867914:29.632974511715364 --orbit 2/24296 \
    --guess 0:1.5707744111706539:1.9779822633625344 --max-steps 40 --quiet --force --json \
    --out alternating_e0.6_up.csv > alternating_e0.6_up.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.632974508867914 \
    --set init.height=1.0468376363956633e-08 --set init.velocity=1.9779822122016597 \
    --set init.phase=1.5717744111706538 --json > alternating_e0.6_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.6 --set drive.voltage=29.632974505356025 \
    --set init.height=1.0468376363956633e-08 --set init.velocity=1.9779822122016597 \
    --set init.phase=1.5717744111706538 --json > alternating_e0.6_simulate_outside.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.44604340574957:29.44604339762535 --orbit 2/114678 \
    --guess 0:1.570994974471532:9.24121856695406 --max-steps 40 --quiet --force --json \
    --out alternating_e0.9_down.csv > alternating_e0.9_down.json
$g continue --config "$cfg" --set contact.restitution=0.9 \
    --vary drive.voltage=29.44604340574957:29.44604341387379 --orbit 2/114678 \
    --guess 0:1.570994974471532:9.24121856695406 --max-steps 40 --quiet --force --json \
    --out alternating_e0.9_up.csv > alternating_e0.9_up.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.44604340574957 \
    --set init.height=4.894668626572687e-08 --set init.velocity=9.241218515793186 \
    --set init.phase=1.5719949744715318 --json > alternating_e0.9_simulate_inside.json
$g simulate --config "$cfg" --set contact.restitution=0.9 --set drive.voltage=29.446043395856176 \
    --set init.height=4.894668626572687e-08 --set init.velocity=9.241218515793186 \
    --set init.phase=1.5719949744715318 --json > alternating_e0.9_simulate_outside.json
