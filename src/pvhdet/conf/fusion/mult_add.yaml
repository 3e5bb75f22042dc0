_target_: pvhdet.models.fusion.MultAddFusion
