_target_: pvhdet.models.occupancy.NoOccupancy
