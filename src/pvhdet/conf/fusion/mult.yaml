_target_: pvhdet.models.fusion.MultFusion
