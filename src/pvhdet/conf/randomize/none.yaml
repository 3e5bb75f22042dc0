# Domain randomization off: the base renderer (every dataset rendered before randomization existed).
# Switch one off with e.g. randomize.people_patterns=false (data configs: data.synth.randomize.people_patterns=false).
_target_: pvhdet.simulator.DomainRandomization
people_shape: false          # heights 1.1..2.05 m (some children), builds 0.8..1.3
people_colours: false        # continuous skin tones, dyed and grey hair, bald heads, any clothing colour
people_patterns: false       # stripes, pinstripes, checks, dots, colour blocks and denim noise on clothes
people_accessories: false    # handbags, shoulder bags; backpacks and hats more often
people_gait: false           # per-person walk-cycle phase, stride length and arm swing
people_postures: false       # people standing still and people sitting on benches (simulated rigs)
scene_textures: false        # ground (cobbles, slabs, bricks, concrete, asphalt; far grass) and facade variety
scene_objects: false         # more distractors: street lamps, trees in the area, signs, parked cars, parasols, columns
scene_buildings: false       # nearer, taller, varied buildings (houses with gables, towers) casting large shadows
light_sun: false             # sun 15..75 degrees high, warm sun and bluish sky light
light_sky: false             # sky colour and gradient: deep blue to overcast grey
light_shadows: false         # shadow darkness; people and objects in cast shadows are lit by the sky only
light_exposure: false        # per-camera exposure and gamma
camera_noise: false          # sensor noise
camera_blur: false           # defocus and motion blur
camera_jpeg: false           # JPEG compression artefacts
camera_white_balance: false  # per-camera colour gains
camera_vignetting: false     # darker image corners
