"""``grasp batch``: one template scenario over many mesh files, on local cores or a Dask cluster.

``spec`` reads the batch file, ``job`` plans one object (on a worker), ``backend`` runs the jobs on
Dask, ``records`` writes each object's files and the summary, ``run`` ties them together.
"""
