# Every domain randomization component on (pvhdet.simulator.DomainRandomization; README "Domain randomization").
# Switch one off with e.g. randomize.people_patterns=false (data configs: data.synth.randomize.people_patterns=false).
_target_: pvhdet.simulator.DomainRandomization
people_shape: true           # heights 1.1..2.05 m (some children), builds 0.8..1.3
people_colours: true         # continuous skin tones, dyed and grey hair, bald heads, any clothing colour
people_patterns: true        # stripes, pinstripes, checks, dots, colour blocks and denim noise on clothes
people_accessories: true     # handbags, shoulder bags; backpacks and hats more often
people_gait: true            # per-person walk-cycle phase, stride length and arm swing
people_postures: true        # people standing still and people sitting on benches (simulated rigs)
scene_textures: true         # ground (cobbles, slabs, bricks, concrete, asphalt; far grass) and facade variety
scene_objects: true          # more distractors: street lamps, trees in the area, signs, parked cars, parasols, columns
scene_buildings: true        # nearer, taller, varied buildings (houses with gables, towers) casting large shadows
light_sun: true              # sun 15..75 degrees high, warm sun and bluish sky light
light_sky: true              # sky colour and gradient: deep blue to overcast grey
light_shadows: true          # shadow darkness; people and objects in cast shadows are lit by the sky only
light_exposure: true         # per-camera exposure and gamma
camera_noise: true           # sensor noise
camera_blur: true            # defocus and motion blur
camera_jpeg: true            # JPEG compression artefacts
camera_white_balance: true   # per-camera colour gains
camera_vignetting: true      # darker image corners
