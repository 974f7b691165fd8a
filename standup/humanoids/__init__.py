"""Other humanoids: a full URDF reduced to the sagittal model, its postures and mapping files."""
