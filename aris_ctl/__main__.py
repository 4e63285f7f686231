from .app.cli import app

if __name__ == "__main__":  # not when multiprocessing (Dask workers) re-imports the main module
    app(prog_name="aris-ctl")
