_target_: pvhdet.models.fusion.MultConcatFusion
