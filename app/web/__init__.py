"""Server-rendered pages: the stored design cases, one report per case, and a form to size a catapult.

Every figure on a page comes from the stored case (``DesignCase.response``);
the form goes through the API's schema (:class:`~app.schemas.designs.DesignRequest`)
and the same service functions as ``POST /api/v1/designs``.
"""
