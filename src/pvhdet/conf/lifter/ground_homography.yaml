# MVDet-style baseline: every view warped onto the ground plane z=0, mean over valid views.
_target_: pvhdet.models.lifter.GroundHomographyLifter
_partial_: true
cache_plans: true
