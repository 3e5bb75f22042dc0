_target_: pvhdet.models.fusion.ConcatFusion
