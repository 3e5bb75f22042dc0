"""Lightning glue: the LightningModule (training and evaluation logic) and its callbacks (result files, figures)."""
