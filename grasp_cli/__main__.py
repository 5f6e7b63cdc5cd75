from grasp_cli.cli import main

main()
