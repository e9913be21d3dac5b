"""User interface: settings, the sidebar panel."""
