_target_: pvhdet.models.fusion.NoFusion
