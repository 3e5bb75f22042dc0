# MVDet-style baseline: every view warped onto the ground plane z=0, mean over valid views.
_target_: pvhdet.models.lifter.GroundHomographyLifter
# grid is passed at build time; of it, only its BEV grid is used (one level at z = 0)
cache_plans: true
