# MVDet-style baseline: every view warped onto the ground plane z=0, mean over valid views.
_target_: pvhdet.models.lifter.GroundHomographyLifter
# bev (the BEV grid) is passed at build time from the data
cache_plans: true
